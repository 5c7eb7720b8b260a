// manifests/palpation_slicer.json, shortened: without a peer it runs and the bridge sends and
// queues nothing; with ReceiveClient attached, everything the bridge says it sent arrived with a
// valid CRC (tool pose as TRANSFORM ToolToRAS, the 640 x 384 overlay and the map as IMAGE).
#include <gtest/gtest.h>

#include "fixture.hpp"

namespace rsoi {
namespace {

// The manifest as shipped, with data paths made absolute (the harness writes it elsewhere), a
// short duration and this test's port.
json Demo(double duration_s, int port, int wait_for_clients) {
  std::ifstream in(std::string(RSOI_MANIFEST_DIR) + "/palpation_slicer.json");
  json m = json::parse(in);
  m["duration"] = duration_s;
  m.erase("plugin_path");
  for (json& i : m["instances"]) {
    if (i["config"].contains("phantom")) {
      i["config"]["phantom"] = std::string(RSOI_MANIFEST_DIR) + "/" + i["config"]["phantom"].get<std::string>();
    }
    if (i["plugin"] == "openigtlink") {
      i["config"]["port"] = port;
      i["config"]["wait_for_clients"] = wait_for_clients;
    }
  }
  return m;
}

TEST_F(BridgeTest, PalpationSlicerRunsWithoutAnyPeerAndQueuesNothing) {
  auto& d = h_.Create(Demo(0.5, port_, 0));
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  std::ifstream in(fs::path(h_.output_dir()) / "openigtlink_slicer.json");
  const json c = json::parse(in);
  EXPECT_EQ(c["clients_connected"], 0);
  EXPECT_EQ(c["bytes_sent"], 0);
  EXPECT_EQ(c["handoff_drops"], 0);  // the network thread kept up with the hand-off ring
  EXPECT_EQ(c["image_drops"], 0);    // nobody to queue for
  EXPECT_EQ(c["warnings"], 0);
}

TEST_F(BridgeTest, PalpationSlicerStreamsToolPoseAndOverlayToReceiveClient) {
  auto& d = h_.Create(Demo(0.5, port_, 1));
  Start(d);
  Child client({kExamples + "/ReceiveClient", Host(), Port()}, Log("receive_client"));
  ASSERT_EQ(Join(), framework::ExitCode::kOk);
  ASSERT_EQ(client.Wait(60.0), 0);
  const std::string out = client.Output();
  std::ifstream in(fs::path(h_.output_dir()) / "openigtlink_slicer.json");
  const json c = json::parse(in);
  EXPECT_EQ(c["clients_connected"], 1);
  EXPECT_EQ(c["sent_transform"], 50);  // 0.5 s at 100 Hz, one tool pose each
  EXPECT_EQ(Count(out, "Receiving TRANSFORM data type."), 50);
  // Every image the bridge sent arrived and passed the CRC; a slow reader may lose the oldest
  // ones, which the bridge counts.
  const int images = c["sent_image"].get<int>();
  EXPECT_GE(images, 1);
  EXPECT_EQ(Count(out, "Receiving IMAGE data type."), images);
  EXPECT_EQ(Count(out, "Dimensions            : (640, 384, 1)") + Count(out, "Device Name           : StiffnessMap"),
            images);
  EXPECT_GE(Count(out, "Device Name           : Overlay"), 1) << out.substr(0, 2000);
  // The tool starts at the slave's initial position (0, 0, 0.02) m: RAS (70, 60, 60) mm.
  EXPECT_NE(out.find("1, 0, 0, 70\n0, 1, 0, 60\n0, 0, 1, 60\n"), std::string::npos) << out.substr(0, 2000);
}

}  // namespace
}  // namespace rsoi
