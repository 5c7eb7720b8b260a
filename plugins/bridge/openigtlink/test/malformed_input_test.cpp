// Malformed input from peers: each kind is dropped (or its peer disconnected) with one warning and
// counted; the bridge neither crashes nor allocates an advertised body; the stream that carried a
// bad message goes on; a peer that connects and sends nothing blocks no one. And bad config.
#include <gtest/gtest.h>

#include "fixture.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

const float kT1[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 10, 20, 30};
const float kT2[12] = {0, 1, 0, -1, 0, 0, 0, 0, 1, -5, 0, 5};  // 90 degrees about z

TEST_F(BridgeTest, MalformedMessagesAreDroppedWithOneWarningEachAndTheStreamGoesOn) {
  json m = testing::DeploymentHarness::Manifest(0.002);  // two steps, each waiting for one good TRANSFORM
  m["instances"] = {Bridge({{"wait_for_clients", 1}, {"await_input_s", 20.0}, {"max_body_bytes", 4096}})};
  m["connections"] = json::array();
  auto& d = h_.Create(m);
  auto& tap = h_.Tap(d, "bridge", "received_transform");
  Start(d);
  igtl_test::RawPeer silent(port_);  // connects and never sends: must not hold anything up
  ASSERT_TRUE(silent.connected());

  igtl_test::RawPeer a(port_);
  auto bad_crc = igtl_test::PackedTransform("Target", kT1);
  bad_crc.back() ^= 0x40;  // one bit of the body: the CRC-64 in the header no longer matches
  a.Send(bad_crc);
  auto unknown = igtl_test::PackedString("Text", "hello");
  igtl_test::SetType(unknown, "NOSUCHTYPE");
  a.Send(unknown);
  auto short_body = igtl_test::PackedTransform("Target", kT1);  // a TRANSFORM body is 48 bytes; announce 40
  igtl_test::SetBodySize(short_body, 40);
  short_body.resize(58 + 40);
  a.Send(short_body);
  auto bad_length = igtl_test::PackedString("Text", "hello");  // string length field past the body
  bad_length[58 + 3] = 200;
  a.Send(bad_length);
  a.Send(igtl_test::PackedTransform("Target", kT1));

  igtl_test::RawPeer b(port_);  // announces a 1 TiB body: disconnected before any allocation
  auto huge = igtl_test::PackedString("Text", "x");
  igtl_test::SetBodySize(huge, std::uint64_t{1} << 40);
  b.Send(huge);
  EXPECT_TRUE(b.ClosedByPeer(20.0));

  {
    igtl_test::RawPeer c(port_);  // half a header, then gone
    auto t = igtl_test::PackedTransform("Target", kT1);
    t.resize(20);
    c.Send(t);
  }
  a.Send(igtl_test::PackedTransform("Target", kT2));
  ASSERT_EQ(Join(), framework::ExitCode::kOk);

  const auto got = testing::Drain<msg::Transform>(tap);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(got[0].translation.isApprox(Eigen::Vector3d(0.010, 0.020, 0.030), 1e-9));
  EXPECT_TRUE(got[0].rotation.isApprox(Eigen::Quaterniond::Identity(), 1e-9));
  EXPECT_TRUE(got[1].translation.isApprox(Eigen::Vector3d(-0.005, 0.0, 0.005), 1e-9));
  EXPECT_NEAR(got[1].rotation.toRotationMatrix()(1, 0), 1.0, 1e-6);  // x -> y
  const json c = Counters();
  EXPECT_EQ(c["bad_crc"], 1);
  EXPECT_EQ(c["unknown_type"], 1);
  EXPECT_EQ(c["bad_body"], 2);
  EXPECT_EQ(c["oversize"], 1);
  EXPECT_EQ(c["truncated"], 1);
  EXPECT_EQ(c["received_transform"], 2);
  EXPECT_EQ(c["clients_connected"], 4);
  EXPECT_EQ(c["warnings"],
            6);  // one each: bad CRC, unknown type, bad TRANSFORM body, bad STRING body, oversize, truncated
}

TEST_F(BridgeTest, ALatePeerIsSentTheNewestValueOfEveryDeviceAndPeersBeyondMaxClientsAreRefused) {
  json m = testing::DeploymentHarness::Manifest(0.001);  // one step, which waits for the first peer's TRANSFORM
  m["instances"] = {{{"id", "scene"}, {"plugin", "test_igtl_scene"}, {"config", json::object()}},
                    Bridge({{"wait_for_clients", 1}, {"max_clients", 2}, {"await_input_s", 20.0}})};
  m["connections"] = {{{"from", "scene.pose"}, {"to", "bridge.pose"}}};
  auto& d = h_.Create(m);
  Start(d);
  igtl_test::RawPeer first(port_);
  EXPECT_EQ(first.Read(58 + 48, 20.0).size(), 58u + 48u);  // the step's pose
  igtl_test::RawPeer late(port_);
  igtl_test::RawPeer refused(port_);
  EXPECT_TRUE(refused.ClosedByPeer(20.0));
  first.Send(igtl_test::PackedTransform("Target", kT1));  // ends the step
  ASSERT_EQ(Join(), framework::ExitCode::kOk);
  const auto welcome = late.ReadAll(20.0);
  ASSERT_EQ(welcome.size(), 58u + 48u);  // the newest TRANSFORM of device Pose, sent on connect
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(welcome.data()) + 2, 9), "TRANSFORM");
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(welcome.data()) + 14, 4), "Pose");
  EXPECT_EQ(first.ReadAll(20.0).size(), 0u);  // nothing more for the first
  const json c = Counters();
  EXPECT_EQ(c["clients_refused"], 1);
  EXPECT_EQ(c["sent_transform"], 2);
  EXPECT_EQ(c["warnings"], 1);
}

TEST_F(BridgeTest, APortInUseDoesNotFailTheRunItIsWarnedAboutOnceAndRetried) {
  igtl_test::Listener holder(port_);  // another program holds the port for the whole run
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {Bridge({{"reconnect_s", 0.001}})};
  m["connections"] = json::array();
  auto& d = h_.Create(m);
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const json c = Counters();
  EXPECT_EQ(c["warnings"], 1);
  EXPECT_EQ(c["clients_connected"], 0);
}

TEST_F(BridgeTest, PeersGetTheBridgeOnceABusyPortIsFreed) {
  auto holder = std::make_unique<igtl_test::Listener>(port_);
  json m = testing::DeploymentHarness::Manifest(0.001);  // one step, waiting for the peer
  m["instances"] = {Bridge({{"reconnect_s", 0.02}, {"wait_for_clients", 1}, {"await_input_s", 20.0}})};
  m["connections"] = json::array();
  auto& d = h_.Create(m);
  auto& tap = h_.Tap(d, "bridge", "received_transform");
  runner_ = std::thread([&d, this] { exit_ = d.Run(); });
  std::this_thread::sleep_for(
      std::chrono::milliseconds(300));  // let activation meet the busy port (order, not a measurement)
  holder.reset();
  std::unique_ptr<igtl_test::RawPeer> peer;
  for (int i = 0; i < 2000 && !(peer && peer->connected()); ++i) {  // hang guard: 20 s
    if (igtl_test::WaitListening(port_, 0.01)) peer = std::make_unique<igtl_test::RawPeer>(port_);
  }
  ASSERT_TRUE(peer && peer->connected());
  auto both = igtl_test::PackedTransform("Target", kT1);  // one write: both arrive together
  const auto second = igtl_test::PackedTransform("Target", kT2);
  both.insert(both.end(), second.begin(), second.end());
  peer->Send(both);
  ASSERT_EQ(Join(), framework::ExitCode::kOk);
  EXPECT_EQ(testing::Drain<msg::Transform>(tap).size(), 2u);
  EXPECT_EQ(Counters()["received_transform"], 2);
}

TEST_F(BridgeTest, APeerThatNeverReadsLosesImagesCountedAndHoldsUpNeitherTheTickNorOtherPeers) {
  // 50 images of 640 x 384 rgb8 (37 MB) to a peer that reads nothing: the kernel's buffers take a
  // few, its queue two, the rest are dropped oldest-first; a reading peer gets every pose.
  json m = testing::DeploymentHarness::Manifest(0.05);
  const json scene = {{"width", 640}, {"height", 384}, {"encoding", "rgb8"}, {"image_every", 1}};
  m["instances"] = {{{"id", "scene"}, {"plugin", "test_igtl_scene"}, {"config", scene}},
                    Bridge({{"wait_for_clients", 2}, {"flush_s", 0.2}})};
  m["connections"] = {{{"from", "scene.image"}, {"to", "bridge.image"}},
                      {{"from", "scene.pose"}, {"to", "bridge.pose"}}};
  auto& d = h_.Create(m);
  Start(d);
  igtl_test::RawPeer stuck(port_);
  Child reader({kExamples + "/ReceiveClient", Host(), Port()}, Log("receive_client"));
  ASSERT_EQ(Join(), framework::ExitCode::kOk);
  ASSERT_EQ(reader.Wait(60.0), 0);
  const json c = Counters();
  EXPECT_GT(c["image_drops"].get<int>(), 0);
  EXPECT_EQ(c["handoff_drops"], 0);
  // Every image handed over is accounted for, per peer: sent, dropped, or still queued at the end.
  EXPECT_EQ(c["sent_image"].get<int>() + c["image_drops"].get<int>() + c["unsent_images"].get<int>(), 2 * 50);
  EXPECT_EQ(Count(reader.Output(), "Receiving TRANSFORM data type."), 50);
  EXPECT_EQ(c["message_drops"], 0);
}

TEST_F(BridgeTest, ANonRigidRobotToRasIsRefusedAtConfigureWithItsPointer) {
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {Bridge({{"robot_to_ras", {{2, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}})};
  m["connections"] = json::array();
  auto& d = h_.Create(m);
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  const std::string error = d.FindInstance("bridge")->stats().last_error;
  EXPECT_NE(error.find("/instances/0/config/robot_to_ras: expected a rigid transform (orthonormal rotation with "
                       "determinant +1, last row [0, 0, 0, 1]; translation in mm), got a matrix whose rotation is "
                       "off orthonormal by 3"),
            std::string::npos)
      << error;
}

TEST_F(BridgeTest, ADeviceNameOverTwentyCharactersIsASchemaError) {
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {Bridge({{"devices", {{"pose", "AVeryLongDeviceNameIndeed"}}}})};
  m["connections"] = json::array();
  const auto errors = h_.Errors(m);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer, "/instances/0/config/devices/pose");
  EXPECT_NE(errors[0].message.find("20"), std::string::npos) << errors[0].message;
}

}  // namespace
}  // namespace rsoi
