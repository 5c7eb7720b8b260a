// RSOI's ROS 2 endpoints against a program RSOI did not write: tests/peers/crtk_psm_peer, a
// native Cyclone DDS program built from the ROS 2 IDL, playing a dVRK PSM's CRTK interface. Each
// test has its own DDS domain (loopback-pinned Cyclone, CYCLONEDDS_URI), so parallel ctest runs
// never meet. The checks read the peer's log, rsoi's summary.json and `rsoi topic` output; the
// sleeps only order events, and every window is many periods long.
#include <chrono>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "peer_test_support.hpp"

namespace {

using namespace rsoi::testing::ros2_peer;  // NOLINT
using rsoi::testing::ChildProcess;

TEST(Ros2Endpoints, DriveTheSimulatedDvrkThroughItsLifecycleAndTeleoperateIt) {
  const fs::path out = Temp("lifecycle");
  const int domain = Domain(1);
  ChildProcess peer(Peer(domain), out / "peer.log");
  ASSERT_TRUE(WaitFor(out / "peer.log", "operating_state DISABLED")) << Slurp(out / "peer.log");
  ChildProcess rsoi(Rsoi({"run", kDir + "dvrk_teleop.json", "--out", (out / "run").string(), "--domain-id",
                          std::to_string(domain), "-q"}),
                    out / "rsoi.log");
  ASSERT_EQ(rsoi.Wait(), 0) << Slurp(out / "rsoi.log");
  peer.Signal(SIGTERM);
  ASSERT_EQ(peer.Wait(), 0);
  const std::string log = Slurp(out / "peer.log");
  // enable on activate ... disable at deactivation, in that order.
  const auto enable = log.find("state_command enable");
  const auto enabled = log.find("operating_state ENABLED");
  const auto disable = log.find("state_command disable");
  ASSERT_NE(enable, std::string::npos) << log;
  ASSERT_NE(enabled, std::string::npos) << log;
  ASSERT_NE(disable, std::string::npos) << log;
  EXPECT_LT(enable, enabled);
  EXPECT_LT(enabled, disable);
  const json s = Summary(out / "run");
  EXPECT_EQ(s["ros2"]["domain_id"], domain);
  const json& cp = Endpoint(s, "slave.arm_measured_cp");
  EXPECT_EQ(cp["topic"], "/PSM1/measured_cp");
  EXPECT_EQ(cp["dds_topic"], "rt/PSM1/measured_cp");
  EXPECT_EQ(cp["matched_publishers"], 1);
  EXPECT_GT(cp["read"].get<int>(), 1000) << "3 s of a 1 kHz peer";
  EXPECT_EQ(cp["undecodable"], 0);
  const json& servo = Endpoint(s, "slave.arm_servo_cp");
  EXPECT_EQ(servo["matched_subscribers"], 1);
  EXPECT_GT(servo["written"].get<int>(), 1000);
  EXPECT_EQ(servo["write_errors"], 0);
  // The peer followed the set-points it was sent: it says how many it received.
  EXPECT_NE(log.find("servo_cp received"), std::string::npos);
}

TEST(Ros2Endpoints, KillingTheArmMakesTheControllerHold) {
  const fs::path out = Temp("kill");
  const int domain = Domain(2);
  auto peer = std::make_unique<ChildProcess>(Peer(domain), out / "peer.log");
  ASSERT_TRUE(WaitFor(out / "peer.log", "operating_state DISABLED"));
  ChildProcess rsoi(
      Rsoi({"run", kDir + "dvrk_teleop.json", "--out", (out / "run").string(), "--domain-id", std::to_string(domain)}),
      out / "rsoi.log");
  ASSERT_TRUE(WaitFor(out / "peer.log", "operating_state ENABLED")) << Slurp(out / "rsoi.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  peer->Signal(SIGKILL);  // no disable, no goodbye: the arm is simply gone
  peer.reset();
  ASSERT_EQ(rsoi.Wait(), 0) << Slurp(out / "rsoi.log");
  const json s = Summary(out / "run");
  EXPECT_GE(Endpoint(s, "slave.arm_measured_cp")["stale_events"].get<int>(), 1);
  // The controller's inputs from the arm went stale, so it sent nothing more (it holds).
  int controller_stale = 0;
  for (const auto& c : s["connections"]) {
    if (c["to"] == "controller.slave_cp") controller_stale = c["stale_events"];
  }
  EXPECT_GE(controller_stale, 1);
  const std::string log = Slurp(out / "rsoi.log");
  EXPECT_NE(log.find("[controller] position inputs stale or absent"), std::string::npos) << log;
  // Once at the kill; on a loaded machine also when the arm's samples were late by more than
  // max_age before it, so the count is not fixed.
  EXPECT_NE(log.find("[slave] the arm's measured_cp went stale "), std::string::npos) << log;
}

TEST(Ros2Endpoints, TopicListEchoAndHzShowThePeersTopicsWithRosNamesAndTypes) {
  const fs::path out = Temp("topic");
  const int domain = Domain(3);
  ChildProcess peer(Peer(domain, {"--period-ms", "10"}), out / "peer.log");
  ASSERT_TRUE(WaitFor(out / "peer.log", "operating_state DISABLED"));
  const std::string d = std::to_string(domain);
  ChildProcess list(Rsoi({"topic", "list", "--domain-id", d, "--wait", "1.5"}), out / "list.txt");
  ASSERT_EQ(list.Wait(), 0) << Slurp(out / "list.txt");
  const std::string topics = Slurp(out / "list.txt");
  EXPECT_NE(topics.find("/PSM1/measured_cp [geometry_msgs/msg/PoseStamped]  1 pub, 0 sub"), std::string::npos)
      << topics;
  EXPECT_NE(topics.find("/PSM1/operating_state [crtk_msgs/msg/OperatingState]"), std::string::npos) << topics;
  EXPECT_NE(topics.find("/PSM1/servo_cp [geometry_msgs/msg/PoseStamped]  0 pub, 1 sub"), std::string::npos) << topics;
  EXPECT_NE(topics.find("/PSM1/body/measured_cf [geometry_msgs/msg/WrenchStamped]"), std::string::npos) << topics;

  ChildProcess echo(Rsoi({"topic", "echo", "/PSM1/measured_cp", "-n", "3", "--domain-id", d}), out / "echo.txt");
  ASSERT_EQ(echo.Wait(), 0) << Slurp(out / "echo.txt");
  std::istringstream lines(Slurp(out / "echo.txt"));
  int n = 0;
  for (std::string line; std::getline(lines, line); ++n) {
    const json j = json::parse(line);
    EXPECT_EQ(j["header"]["frame_id"], "PSM1_base");
    EXPECT_EQ(j["position"], json::parse(R"({"x": 0.0, "y": 0.0, "z": 0.02})")) << "the peer's initial position";
  }
  EXPECT_EQ(n, 3);

  ChildProcess latched(Rsoi({"topic", "echo", "/PSM1/operating_state", "-n", "1", "--domain-id", d}),
                       out / "state.txt");
  ASSERT_EQ(latched.Wait(), 0);
  EXPECT_EQ(json::parse(Slurp(out / "state.txt"))["state"], "DISABLED") << "latched: heard although sent before";

  ChildProcess hz(Rsoi({"topic", "hz", "/PSM1/measured_cp", "-n", "2", "--domain-id", d}), out / "hz.txt");
  ASSERT_EQ(hz.Wait(), 0);
  const std::string rate = Slurp(out / "hz.txt");
  const auto at = rate.rfind("average rate: ");
  ASSERT_NE(at, std::string::npos) << rate;
  const double hz_value = std::stod(rate.substr(at + 14));
  EXPECT_GT(hz_value, 50.0) << "a 100 Hz publisher, however loaded the machine";
  EXPECT_LT(hz_value, 200.0);

  ChildProcess missing(Rsoi({"topic", "echo", "/PSM1/measured_pc", "--domain-id", d, "--wait", "1"}),
                       out / "missing.txt");
  EXPECT_EQ(missing.Wait(), 2);
  EXPECT_NE(Slurp(out / "missing.txt").find("error: no topic \"/PSM1/measured_pc\" on domain " + d), std::string::npos)
      << Slurp(out / "missing.txt");
  EXPECT_NE(Slurp(out / "missing.txt").find("did you mean \"/PSM1/measured_cp\"?"), std::string::npos)
      << Slurp(out / "missing.txt");
}

}  // namespace

namespace {

TEST(Ros2Endpoints, TheGraphShowsEachTopicAsANodeWithItsPublishersAndSubscribers) {
  const fs::path out = Temp("graph");
  ChildProcess graph(Rsoi({"graph", kDir + "dvrk_teleop.json"}), out / "graph.dot");
  ASSERT_EQ(graph.Wait(), 0) << Slurp(out / "graph.dot");
  const std::string dot = Slurp(out / "graph.dot");
  EXPECT_NE(
      dot.find(R"("ros2:/PSM1/servo_cp" [shape=box, style=rounded, color=darkgreen, label="ROS 2\n/PSM1/servo_cp"];)"),
      std::string::npos)
      << dot;
  EXPECT_NE(dot.find(R"("slave":arm_servo_cp -> "ros2:/PSM1/servo_cp" [label="Pose/1\ndefault", color=darkgreen];)"),
            std::string::npos)
      << dot;
  EXPECT_NE(
      dot.find(R"("ros2:/PSM1/operating_state" -> "slave":arm_operating_state [label="OperatingState/1\nlatched")"),
      std::string::npos)
      << dot;
}

}  // namespace
