#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

json Arm(const json& config = json::object()) { return {{"id", "arm"}, {"plugin", "sim_arm"}, {"config", config}}; }

json Force(const std::string& id, std::vector<double> f) {
  return {{"id", id}, {"plugin", "signal_source"}, {"config", {{"shape", "constant"}, {"amplitude", f}}}};
}

class SimArmTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(SimArmTest, IntegratesNewtonsLawWithSemiImplicitEuler) {
  json m = testing::DeploymentHarness::Manifest(0.1);
  m["instances"] = {Arm({{"mass_kg", 0.1}, {"damping_ns_per_m", 0.0}}), Force("cmd", {0.2, 0.0, 0.0})};
  m["connections"] = {{{"from", "cmd.wrench"}, {"to", "arm.servo_cf"}}};
  auto& d = h_.Create(m);
  auto& cp = h_.Tap(d, "arm", "measured_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto poses = testing::Drain<msg::Pose>(cp);
  ASSERT_EQ(poses.size(), 100u);
  // v_k = k a dt, x_k = a dt^2 k (k + 1) / 2 with a = 2 m/s^2.
  EXPECT_NEAR(poses[99].position.x(), 2.0 * 1e-6 * 100 * 101 / 2, 1e-12);
}

TEST_F(SimArmTest, HoldsStillAndAppliesNoForceWhenItsCommandGoesStale) {
  json m = testing::DeploymentHarness::Manifest(0.3);
  m["instances"] = {Arm(), Force("cmd", {0.5, 0.0, 0.0}), Force("hand", {0.0, 0.3, 0.0})};
  m["connections"] = {{{"from", "cmd.wrench"}, {"to", "arm.servo_cf"}, {"max_age", 0.005}},
                      {{"from", "hand.wrench"}, {"to", "arm.external_wrench"}}};
  m["modes"] = {{"initial", "on"},
                {"sets", {{"on", {"cmd", "hand"}}, {"off", {"hand"}}}},
                {"schedule", {{{"at", 0.1}, {"mode", "off"}}}}};
  auto& d = h_.Create(m);
  auto& cp = h_.Tap(d, "arm", "measured_cp");
  auto& cf = h_.Tap(d, "arm", "measured_cf");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto poses = testing::Drain<msg::Pose>(cp);
  const auto forces = testing::Drain<msg::Wrench>(cf);
  ASSERT_EQ(poses.size(), 300u);
  EXPECT_GT(poses[99].position.x(), 0.001) << "moved while commanded";
  EXPECT_EQ(forces[50].force, Eigen::Vector3d(0.5, 0, 0));
  // Stale from 5 ms after the source stopped: held still, even with the hand still pushing.
  for (std::size_t k = 110; k < 300; ++k) {
    EXPECT_EQ(poses[k].position, poses[110].position) << k;
    EXPECT_EQ(forces[k].force, Eigen::Vector3d::Zero()) << k;
  }
}

TEST_F(SimArmTest, RefusesForceWhenDisabled) {
  json m = testing::DeploymentHarness::Manifest(0.05);
  m["instances"] = {Arm({{"start_enabled", false}}), Force("cmd", {1.0, 0.0, 0.0})};
  m["connections"] = {{{"from", "cmd.wrench"}, {"to", "arm.servo_cf"}}};
  auto& d = h_.Create(m);
  auto& cp = h_.Tap(d, "arm", "measured_cp");
  auto& cf = h_.Tap(d, "arm", "measured_cf");
  auto& st = h_.Tap(d, "arm", "operating_state");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  for (const auto& w : testing::Drain<msg::Wrench>(cf)) EXPECT_EQ(w.force, Eigen::Vector3d::Zero());
  for (const auto& p : testing::Drain<msg::Pose>(cp)) EXPECT_EQ(p.position, Eigen::Vector3d::Zero());
  EXPECT_EQ(testing::Drain<msg::OperatingState>(st).back().state, msg::OperatingState::State::kDisabled);
}

TEST_F(SimArmTest, RefusesForceOutOfActiveAndRestartsAtRestWhenReactivated) {
  json m = testing::DeploymentHarness::Manifest(0.2);
  m["instances"] = {Arm(), Force("cmd", {1.0, 0.0, 0.0})};
  m["connections"] = {{{"from", "cmd.wrench"}, {"to", "arm.servo_cf"}}};
  m["modes"] = {{"initial", "on"},
                {"sets", {{"on", {"arm", "cmd"}}, {"off", {"cmd"}}}},
                {"schedule", {{{"at", 0.05}, {"mode", "off"}}, {{"at", 0.15}, {"mode", "on"}}}}};
  auto& d = h_.Create(m);
  auto& cf = h_.Tap(d, "arm", "measured_cf");
  auto& cp = h_.Tap(d, "arm", "measured_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto forces = testing::Drain<msg::Wrench>(cf);
  const auto poses = testing::Drain<msg::Pose>(cp);
  ASSERT_EQ(forces.size(), 100u) << "no sample, so no force, while inactive (0.05 .. 0.15 s)";
  for (std::size_t k = 0; k + 1 < poses.size(); ++k) {
    if (poses[k].header.stamp_ns < 100'000'000 && poses[k + 1].header.stamp_ns > 100'000'000) {
      EXPECT_LT(poses[k + 1].position.x(), 1e-4) << "re-activated at the initial position";
    }
  }
}

TEST_F(SimArmTest, ReportsTheForceLimitInsteadOfClippingSilently) {
  json m = testing::DeploymentHarness::Manifest(0.02);
  m["instances"] = {Arm(), Force("cmd", {0.0, 20.0, 0.0})};
  m["connections"] = {{{"from", "cmd.wrench"}, {"to", "arm.servo_cf"}}};
  auto& d = h_.Create(m);
  auto& cf = h_.Tap(d, "arm", "measured_cf");
  auto& req = h_.Tap(d, "arm", "requested_cf");
  auto& st = h_.Tap(d, "arm", "operating_state");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_NEAR(testing::Drain<msg::Wrench>(cf).back().force.y(), 8.5, 1e-12);
  EXPECT_EQ(testing::Drain<msg::Wrench>(req).back().force.y(), 20.0);
  EXPECT_TRUE(testing::Drain<msg::OperatingState>(st).back().is_busy);
}

TEST_F(SimArmTest, StopsAtTheWorkspaceBoxAndReportsTheStopsForce) {
  json m = testing::DeploymentHarness::Manifest(0.5);
  m["instances"] = {Arm({{"workspace_min", {-0.01, -0.01, -0.01}}, {"workspace_max", {0.005, 0.01, 0.01}}}),
                    Force("cmd", {2.0, 0.0, 0.0})};
  m["connections"] = {{{"from", "cmd.wrench"}, {"to", "arm.servo_cf"}}};
  auto& d = h_.Create(m);
  auto& cp = h_.Tap(d, "arm", "measured_cp");
  auto& wall = h_.Tap(d, "arm", "workspace_contact");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(testing::Drain<msg::Pose>(cp).back().position.x(), 0.005);
  const auto contacts = testing::Drain<msg::ContactEvent>(wall);
  EXPECT_FALSE(contacts.front().in_contact);
  EXPECT_TRUE(contacts.back().in_contact);
  EXPECT_NEAR(contacts.back().normal_force, 2.0, 1e-9) << "the stop balances the commanded force";
  EXPECT_NEAR(contacts.back().location.x(), 0.005, 1e-3);
}

TEST_F(SimArmTest, TracksServoCpWithItsInternalPd) {
  json m = testing::DeploymentHarness::Manifest(1.0);
  m["instances"] = {
      Arm(), {{"id", "target"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", {0.01, 0.0, 0.02}}}}}};
  m["connections"] = {{{"from", "target.measured_cp"}, {"to", "arm.servo_cp"}}};
  auto& d = h_.Create(m);
  auto& cp = h_.Tap(d, "arm", "measured_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_LT((testing::Drain<msg::Pose>(cp).back().position - Eigen::Vector3d(0.01, 0.0, 0.02)).norm(), 1e-5);
}

TEST_F(SimArmTest, RefusesAnInitialPositionOutsideTheWorkspace) {
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {Arm({{"initial_position", {1.0, 0.0, 0.0}}})};
  auto& d = h_.Create(m);
  EXPECT_NE(d.Run(), framework::ExitCode::kOk);
}

}  // namespace
}  // namespace rsoi
