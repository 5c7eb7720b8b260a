#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

class MockRobotTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(MockRobotTest, HoldsStillWithoutACommandAndReportsEnabled) {
  json m = testing::DeploymentHarness::Manifest(0.05);
  m["instances"] = {{{"id", "arm"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", {0.0, 0.0, 0.05}}}}}};
  auto& d = h_.Create(m);
  auto& cp = h_.Tap(d, "arm", "measured_cp");
  auto& st = h_.Tap(d, "arm", "operating_state");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto poses = testing::Drain<msg::Pose>(cp);
  ASSERT_EQ(poses.size(), 50u);
  EXPECT_EQ(poses.back().position, Eigen::Vector3d(0, 0, 0.05));
  EXPECT_EQ(testing::Drain<msg::OperatingState>(st).back().state, msg::OperatingState::State::kEnabled);
}

TEST_F(MockRobotTest, TracksAFreshSetPointAndHoldsWhenItGoesStale) {
  json m = testing::DeploymentHarness::Manifest(0.4);
  // A second mock robot, parked at x = 1 cm, is the set-point source; it stops at 0.2 s.
  m["instances"] = {{{"id", "arm"}, {"plugin", "mock_robot"}, {"config", {{"time_constant_s", 0.01}}}},
                    {{"id", "cmd"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", {0.01, 0.0, 0.0}}}}}};
  m["connections"] = {{{"from", "cmd.measured_cp"}, {"to", "arm.servo_cp"}, {"max_age", 0.005}}};
  m["modes"] = {{"initial", "on"},
                {"sets", {{"on", {"cmd"}}, {"off", json::array()}}},
                {"schedule", {{{"at", 0.2}, {"mode", "off"}}}}};
  auto& d = h_.Create(m);
  auto& cp = h_.Tap(d, "arm", "measured_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto poses = testing::Drain<msg::Pose>(cp);
  ASSERT_EQ(poses.size(), 400u);
  EXPECT_NEAR(poses[199].position.x(), 0.01, 1e-6) << "converged after 20 time constants";
  EXPECT_EQ(poses[399].position, poses[210].position) << "holds still once servo_cp is stale";
  EXPECT_EQ(d.Summary()["connections"][0]["stale_events"], 1);
}

TEST_F(MockRobotTest, AppliesForceOnlyWhenEnabled) {
  json m = testing::DeploymentHarness::Manifest(0.02);
  m["instances"] = {{{"id", "arm"}, {"plugin", "mock_robot"}, {"config", {{"start_enabled", false}}}},
                    {{"id", "force"}, {"plugin", "test_relay"}}};
  m["connections"] = {{{"from", "force.wrench"}, {"to", "arm.servo_cf"}}};
  auto& d = h_.Create(m);
  auto& cf = h_.Tap(d, "arm", "measured_cf");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  for (const auto& w : testing::Drain<msg::Wrench>(cf)) EXPECT_EQ(w.force, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace rsoi
