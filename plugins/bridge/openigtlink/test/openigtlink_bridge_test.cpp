// The OpenIGTLink bridge against programs we did not write: the reference examples of Debian's
// openigtlink-examples, compiled by this build from the packaged sources (ReceiveClient,
// PolyDataClient, TrackerClient, StringClient), and hand-broken messages made with libOpenIGTLink.
// The deployments run on the sim clock; activation waits for the peers (wait_for_clients) and,
// where peers send, each step waits for their next message (await_input_s), so every count below
// is exact. Time limits are hang guards only.
#include <cmath>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <igtlMath.h>

#include "fixture.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

// 30 steps of the scene: 30 poses, images at steps 1, 11, 21 (rgb8, mono8, mono16), a cloud, one
// contact, one palpation (POINT list + POLYDATA model), one mode acknowledgement (STRING + STATUS).
json SceneManifest(const json& bridge) {
  json m = testing::DeploymentHarness::Manifest(0.03);
  m["instances"] = {{{"id", "scene"}, {"plugin", "test_igtl_scene"}, {"config", json::object()}}, bridge};
  m["connections"] = json::array();
  for (const char* p : {"pose", "image", "cloud", "contact", "estimate", "mode_ack"}) {
    json c = {{"from", std::string("scene.") + p}, {"to", std::string("bridge.") + p}};
    if (std::string(p) != "pose") c.merge_patch({{"policy", "queue"}, {"depth", 64}});
    m["connections"].push_back(c);
  }
  return m;
}

TEST_F(BridgeTest, TwoReceiveClientsEachGetTransformImagePointStringAndStatusWithValidCrcs) {
  auto& d = h_.Create(SceneManifest(Bridge({{"wait_for_clients", 2},
                                            {"client_image_queue", 8},
                                            {"k_min", 1000},
                                            {"k_max", 2000},
                                            {"stiffness_units", "N/m"}})));
  Start(d);
  Child first({kExamples + "/ReceiveClient", Host(), Port()}, Log("receive_client_1"));
  Child second({kExamples + "/ReceiveClient", Host(), Port()}, Log("receive_client_2"));
  ASSERT_EQ(Join(), framework::ExitCode::kOk);
  ASSERT_EQ(first.Wait(20.0), 0) << "ReceiveClient did not exit when the bridge closed";
  ASSERT_EQ(second.Wait(20.0), 0);
  for (const std::string& out : {first.Output(), second.Output()}) {
    // ReceiveClient prints a TRANSFORM's matrix, an IMAGE's geometry, a POINT's elements, a STRING's
    // text and a STATUS block only when Unpack(1) passed the CRC-64 check.
    EXPECT_EQ(Count(out, "Receiving TRANSFORM data type."), 30) << out;
    EXPECT_EQ(Count(out, "1, 0, 0, 10\n0, 1, 0, 20\n0, 0, 1, 30\n0, 0, 0, 1\n"), 30) << out;  // (0.01, 0.02, 0.03) m
    EXPECT_EQ(Count(out, "Receiving IMAGE data type."), 3);
    EXPECT_EQ(Count(out, "Dimensions            : (64, 48, 1)"), 3) << out;
    EXPECT_EQ(Count(out, "Scalar Type           : 3"), 2);  // rgb8, mono8: uint8
    EXPECT_EQ(Count(out, "Scalar Type           : 5"), 1);  // mono16: uint16
    EXPECT_EQ(Count(out, "Device Name           : Image"), 3);
    EXPECT_EQ(Count(out, "Receiving POINT data type."), 2);
    EXPECT_EQ(Count(out, " Name      : C1 0.5 N"), 1) << out;
    EXPECT_EQ(Count(out, " Name      : P1 k=1234.5 N/m"), 1) << out;
    EXPECT_EQ(Count(out, " Position  : ( 10.000000, 20.000000, 30.000000 )"), 2) << out;
    EXPECT_EQ(Count(out, " RGBA      : ( 255, 0, 0, 255 )"), 0);  // 1234.5 in [1000, 2000] is not red
    EXPECT_EQ(Count(out, "Encoding: 3; String: mode palpation (from idle, request 7): ok"), 1) << out;
    EXPECT_EQ(Count(out, "========== STATUS =========="), 1);
    EXPECT_EQ(Count(out, " Code      : 1"), 1);
    // ReceiveClient 1.11 has no POLYDATA case: it names the type and skips the body (PolyDataClient
    // checks those below).
    EXPECT_EQ(Count(out, "Receiving : POLYDATA"), 2);
  }
  const json c = Counters();  // counted per peer
  EXPECT_EQ(c["clients_connected"], 2);
  EXPECT_EQ(c["sent_transform"], 60);
  EXPECT_EQ(c["sent_image"], 6);
  EXPECT_EQ(c["sent_polydata"], 4);
  EXPECT_EQ(c["sent_point"], 4);
  EXPECT_EQ(c["image_drops"], 0);
  EXPECT_EQ(c["handoff_drops"], 0);
  EXPECT_EQ(c["warnings"], 0);
}

TEST_F(BridgeTest, RobotToRasMapsEveryPoseAndPointAndTheOtherMessageChoicesArriveToo) {
  // RAS = 90 degrees about z, then +100 mm along R: robot (10, 20, 30) mm -> RAS (80, 10, 30).
  const json m90 = {{0, -1, 0, 100}, {1, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  auto& d = h_.Create(SceneManifest(Bridge({{"wait_for_clients", 1},
                                            {"robot_to_ras", m90},
                                            {"cloud_as", "point"},
                                            {"contact_as", "string"},
                                            {"estimate_as", "string"},
                                            {"stiffness_units", "N/m"},
                                            {"devices", {{"pose", "ToolToRAS"}}}})));
  Start(d);
  Child client({kExamples + "/ReceiveClient", Host(), Port()}, Log("receive_client"));
  ASSERT_EQ(Join(), framework::ExitCode::kOk);
  ASSERT_EQ(client.Wait(20.0), 0);
  const std::string out = client.Output();
  EXPECT_EQ(Count(out, "0, -1, 0, 80\n1, 0, 0, 10\n0, 0, 1, 30\n0, 0, 0, 1\n"), 30) << out.substr(0, 1500);
  // The cloud as POINT: robot (1, 2, 3) mm -> RAS (98, 1, 3).
  EXPECT_EQ(Count(out, " Name      : Cloud-0"), 1) << out;
  EXPECT_EQ(Count(out, " Position  : ( 98.000000, 1.000000, 3.000000 )"), 1) << out;
  EXPECT_EQ(Count(out, " RGBA      : ( 255, 0, 0, 255 )"), 1);
  EXPECT_EQ(Count(out, "String: contact 1 at (80.00, 10.00, 30.00) mm RAS, 0.500 N"), 1) << out;
  EXPECT_EQ(Count(out, "String: palpation 1: stiffness 1234.5 N/m at (80.00, 10.00, 30.00) mm RAS"), 1) << out;
  EXPECT_EQ(Count(out, "Receiving : POLYDATA"), 0);  // nothing sent as POLYDATA in these choices
}

TEST_F(BridgeTest, PolyDataClientReadsTheColouredCloudWithAValidCrc) {
  json m = SceneManifest(Bridge({{"wait_for_clients", 1}}));
  m["connections"] = {{{"from", "scene.cloud"}, {"to", "bridge.cloud"}}};
  auto& d = h_.Create(m);
  Start(d);
  Child client({kExamples + "/PolyDataClient", Host(), Port()}, Log("polydata_client"));
  ASSERT_EQ(Join(), framework::ExitCode::kOk);
  client.Wait(20.0);
  const std::string out = client.Output();
  EXPECT_EQ(Count(out, "========== PolyData Contents =========="), 1) << out;  // printed after the CRC passed
  EXPECT_EQ(Count(out, "  point[0] = (1, 2, 3)"), 1) << out;                   // mm
  EXPECT_EQ(Count(out, "  point[2] = (7, 8, 9)"), 1) << out;
  EXPECT_EQ(Count(out, "  cell[2] = (2, 2)"), 1)
      << out;  // one vertex per point (the example prints the first id twice)
}

// TrackerClient's matrices (its GetRandomTestMatrix, restated): position 50 (cos, sin, cos) phi,
// quaternion (0, 2/3 cos theta, 1/sqrt 3, 2/3 sin theta) normalised by QuaternionToMatrix.
void TrackerMatrix(int k, igtl::Matrix4x4& m) {
  float phi = 0.0f, theta = 0.0f;
  for (int i = 0; i < k; ++i) {
    phi = static_cast<float>(phi + 0.2);  // as the example: float + double, stored as float
    theta = static_cast<float>(theta + 0.1);
  }
  float q[4] = {0.0f, static_cast<float>(0.6666666666 * std::cos(theta)), static_cast<float>(0.577350269189626),
                static_cast<float>(0.6666666666 * std::sin(theta))};
  igtl::QuaternionToMatrix(q, m);
  m[0][3] = static_cast<float>(50.0 * std::cos(phi));
  m[1][3] = static_cast<float>(50.0 * std::sin(phi));
  m[2][3] = static_cast<float>(50.0 * std::cos(phi));
}

TEST_F(BridgeTest, TrackerClientTransformsArriveOnTheOutputPortInTheRobotFrame) {
  json m = testing::DeploymentHarness::Manifest(0.02);
  m["instances"] = {Bridge({{"wait_for_clients", 1}, {"await_input_s", 20.0}, {"robot_frame_id", "slave"}})};
  m["connections"] = json::array();
  auto& d = h_.Create(m);
  auto& tap = h_.Tap(d, "bridge", "received_transform");
  Start(d);
  Child tracker({kExamples + "/TrackerClient", Host(), Port(), "1000"}, Log("tracker_client"));
  ASSERT_EQ(Join(), framework::ExitCode::kOk);
  tracker.Kill();
  const auto got = testing::Drain<msg::Transform>(tap);
  ASSERT_GE(got.size(), 20u);  // every step waited for at least one
  for (std::size_t k = 0; k < got.size(); ++k) {
    igtl::Matrix4x4 want;
    TrackerMatrix(static_cast<int>(k), want);
    const Eigen::Matrix3d r = got[k].rotation.toRotationMatrix();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(r(i, j), want[i][j], 2e-6) << "transform " << k;
      EXPECT_NEAR(got[k].translation[i] * 1000.0, want[i][3], 1e-4) << "transform " << k;  // mm -> m
    }
    EXPECT_EQ(got[k].child_frame_id, "Tracker");
    EXPECT_EQ(got[k].header.frame_id, "slave");
  }
  EXPECT_EQ(Counters()["received_transform"].get<std::size_t>() >= got.size(), true);
}

TEST_F(BridgeTest, AsAClientItReconnectsToTrackerServerWithoutARestart) {
  // TrackerServer sends 100 TRANSFORMs per connection, then drops it when its next accept times
  // out: 150 steps that each wait for a transform need a second connection.
  Child server({kExamples + "/TrackerServer", Port(), "1000"}, Log("tracker_server"));
  ASSERT_TRUE(igtl_test::WaitListening(port_, 20.0)) << server.Output();
  json m = testing::DeploymentHarness::Manifest(0.15);
  m["instances"] = {
      Bridge({{"role", "client"}, {"reconnect_s", 0.05}, {"wait_for_clients", 1}, {"await_input_s", 20.0}})};
  m["connections"] = json::array();
  auto& d = h_.Create(m);
  auto& tap = h_.Tap(d, "bridge", "received_transform");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  server.Kill();
  EXPECT_GE(testing::Drain<msg::Transform>(tap).size(), 150u);
  const json c = Counters();
  EXPECT_GE(c["clients_connected"].get<int>(), 2);
  EXPECT_GE(c["received_transform"].get<int>(), 150);
}

TEST_F(BridgeTest, MappedStringCommandsFromStringClientBecomeModeCommands) {
  json m = testing::DeploymentHarness::Manifest(0.004);
  m["instances"] = {Bridge({{"wait_for_clients", 1},
                            {"await_input_s", 20.0},
                            {"mode_commands", {{"Network", "palpation"}, {"Protocol", "idle"}}}})};
  m["connections"] = json::array();
  auto& d = h_.Create(m);
  auto& tap = h_.Tap(d, "bridge", "mode_command");
  Start(d);
  Child strings({kExamples + "/StringClient", Host(), Port(), "200"}, Log("string_client"));
  ASSERT_EQ(Join(), framework::ExitCode::kOk);
  strings.Kill();
  const auto got = testing::Drain<msg::ModeCommand>(tap);
  ASSERT_GE(got.size(), 4u);
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].mode, k % 2 == 0 ? "palpation" : "idle");
    EXPECT_EQ(got[k].request_id, k + 1);
  }
  const json c = Counters();
  EXPECT_GE(c["unmapped_strings"].get<int>(), 3);  // "OpenIGTLink", "Communication", "Image Guided Therapy"
  EXPECT_EQ(c["warnings"], 1);                     // one warning for that peer, the rest counted
}

}  // namespace
}  // namespace rsoi
