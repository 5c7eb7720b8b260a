// crtk_arm against a local stand-in for the remote arm: a sim_arm wired to the arm_* ports as the
// arm's topics would be (the ROS 2 path itself is tested with the simulated dVRK peer in
// tests/integration/ros2).
#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using msg::OperatingState;
using msg::StateCommand;
using nlohmann::json;

json Manifest(double duration) {
  json m = testing::DeploymentHarness::Manifest(duration);
  m["instances"] = {{{"id", "client"}, {"plugin", "crtk_arm"}, {"config", {{"frame_id", "PSM1"}}}},
                    {{"id", "arm"},
                     {"plugin", "sim_arm"},
                     {"config", {{"start_enabled", false}, {"initial_position", {0.01, 0.0, 0.02}}}}}};
  m["connections"] = {
      {{"from", "arm.measured_cp"}, {"to", "client.arm_measured_cp"}, {"delay", 1}, {"max_age", 0.005}},
      {{"from", "arm.measured_cv"}, {"to", "client.arm_measured_cv"}, {"delay", 1}},
      {{"from", "arm.measured_cf"}, {"to", "client.arm_measured_cf"}, {"delay", 1}},
      {{"from", "arm.operating_state"}, {"to", "client.arm_operating_state"}, {"delay", 1}},
      {{"from", "client.arm_servo_cp"}, {"to", "arm.servo_cp"}},
      {{"from", "client.arm_state_command"}, {"to", "arm.state_command"}, {"policy", "queue"}, {"depth", 8}}};
  return m;
}

class CrtkArmTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(CrtkArmTest, EnablesTheArmThenHoldsItWhereItIsWithoutASetpoint) {
  auto& d = h_.Create(Manifest(0.1));
  auto& commands = h_.Tap(d, "client", "arm_state_command");
  auto& servo = h_.Tap(d, "client", "arm_servo_cp");
  auto& cp = h_.Tap(d, "client", "measured_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto sent = testing::Drain<StateCommand>(commands);
  ASSERT_GE(sent.size(), 2u);
  EXPECT_EQ(sent.front().command, StateCommand::Command::kEnable);
  EXPECT_EQ(sent.back().command, StateCommand::Command::kDisable) << "deactivation disables the arm";
  const auto setpoints = testing::Drain<msg::Pose>(servo);
  // Commands start once the arm reports ENABLED (a few ticks for the round trip), then hold the
  // position it had.
  ASSERT_GT(setpoints.size(), 90u);
  for (const auto& s : setpoints) EXPECT_NEAR((s.position - Eigen::Vector3d(0.01, 0.0, 0.02)).norm(), 0.0, 1e-9);
  const auto poses = testing::Drain<msg::Pose>(cp);
  ASSERT_FALSE(poses.empty());
  EXPECT_EQ(poses.back().header.frame_id, "PSM1");
}

TEST_F(CrtkArmTest, WithholdsOutputsAndSetpointsWhileTheArmsMeasurementIsStale) {
  json m = Manifest(0.3);
  m["modes"] = {{"initial", "up"},
                {"sets", {{"up", {"client", "arm"}}, {"arm_lost", {"client"}}}},
                {"schedule", {{{"at", 0.1}, {"mode", "arm_lost"}}}}};
  auto& d = h_.Create(m);
  auto& cp = h_.Tap(d, "client", "measured_cp");
  auto& servo = h_.Tap(d, "client", "arm_servo_cp");
  auto& state = h_.Tap(d, "client", "operating_state");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto poses = testing::Drain<msg::Pose>(cp);
  const auto setpoints = testing::Drain<msg::Pose>(servo);
  const auto states = testing::Drain<OperatingState>(state);
  // The arm stops at 0.1 s; its last sample is stale 5 ms later: nothing after about 0.106 s.
  ASSERT_FALSE(poses.empty());
  EXPECT_LT(poses.back().header.stamp_ns, FromSeconds(0.107));
  ASSERT_FALSE(setpoints.empty());
  EXPECT_LT(setpoints.back().header.stamp_ns, FromSeconds(0.107));
  ASSERT_EQ(states.size(), 300u) << "the state is reported every tick";
  EXPECT_EQ(states[50].state, OperatingState::State::kEnabled);
  EXPECT_EQ(states.back().state, OperatingState::State::kFault);
}

TEST_F(CrtkArmTest, ForwardsAFreshSetpointAndTheGraphsStateCommands) {
  json m = Manifest(0.2);
  // A second arm, pushed along x, is the set-point source; a mode switch stops it at 0.1 s.
  m["instances"].push_back(
      {{"id", "leader"}, {"plugin", "sim_arm"}, {"config", {{"initial_position", {0.0, 0.0, 0.0}}}}});
  m["instances"].push_back(
      {{"id", "push"}, {"plugin", "signal_source"}, {"config", {{"shape", "constant"}, {"amplitude", {0.2, 0, 0}}}}});
  m["connections"].push_back({{"from", "push.wrench"}, {"to", "leader.external_wrench"}});
  m["connections"].push_back({{"from", "leader.measured_cp"}, {"to", "client.servo_cp"}, {"max_age", 0.005}});
  m["modes"] = {{"initial", "led"},
                {"sets", {{"led", {"client", "arm", "leader", "push"}}, {"alone", {"client", "arm"}}}},
                {"schedule", {{{"at", 0.1}, {"mode", "alone"}}}}};
  auto& d = h_.Create(m);
  auto& servo = h_.Tap(d, "client", "arm_servo_cp");
  auto& lead = h_.Tap(d, "leader", "measured_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto setpoints = testing::Drain<msg::Pose>(servo);
  const auto leader = testing::Drain<msg::Pose>(lead);
  ASSERT_GT(setpoints.size(), 150u);
  ASSERT_GE(leader.size(), 99u);
  // While the leader runs, the set-point is its position of the same tick.
  const auto at = [](const std::vector<msg::Pose>& v, TimeNs t) {
    for (const auto& p : v) {
      if (p.header.stamp_ns == t) return p.position;
    }
    return Eigen::Vector3d(Eigen::Vector3d::Constant(-1));
  };
  EXPECT_EQ(at(setpoints, FromSeconds(0.05)), at(leader, FromSeconds(0.05)));
  // Stale from about 0.105 s: held at the arm's position of that moment from then on.
  const Eigen::Vector3d held = at(setpoints, FromSeconds(0.11));
  EXPECT_NE(held, at(setpoints, FromSeconds(0.05)));
  EXPECT_EQ(at(setpoints, FromSeconds(0.15)), held);
  EXPECT_EQ(at(setpoints, FromSeconds(0.199)), held);
}

}  // namespace
}  // namespace rsoi
