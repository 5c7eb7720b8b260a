#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

json Parked(const std::string& id, std::vector<double> at) {
  return {{"id", id}, {"plugin", "mock_robot"}, {"config", {{"initial_position", at}}}};
}

json WireArms(const std::string& master, const std::string& slave) {
  return {{{"from", master + ".measured_cp"}, {"to", "pp.master_cp"}},
          {{"from", master + ".measured_cv"}, {"to", "pp.master_cv"}},
          {{"from", slave + ".measured_cp"}, {"to", "pp.slave_cp"}},
          {{"from", slave + ".measured_cv"}, {"to", "pp.slave_cv"}}};
}

class PositionPositionTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(PositionPositionTest, CommandsThePdForceOfTheScaledPositionError) {
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {Parked("m", {0.01, 0.0, 0.0}),
                    Parked("s", {0.0, 0.002, 0.0}),
                    {{"id", "pp"}, {"plugin", "position_position"}, {"config", {{"position_scale", 0.5}}}}};
  m["connections"] = WireArms("m", "s");
  auto& d = h_.Create(m);
  auto& fs = h_.Tap(d, "pp", "slave_servo_cf");
  auto& fm = h_.Tap(d, "pp", "master_servo_cf");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  // e = 0.5 * (0.01, 0, 0) - (0, 0.002, 0); slave 400 e; master -400 e / 0.5.
  const Eigen::Vector3d e(0.005, -0.002, 0.0);
  EXPECT_LT((testing::Drain<msg::Wrench>(fs).back().force - 400.0 * e).norm(), 1e-12);
  EXPECT_LT((testing::Drain<msg::Wrench>(fm).back().force + 800.0 * e).norm(), 1e-12);
}

TEST_F(PositionPositionTest, TheSlaveArmTracksTheMasterArm) {
  json m = testing::DeploymentHarness::Manifest(1.0);
  m["instances"] = {{{"id", "master"}, {"plugin", "sim_arm"}, {"config", {{"mass_kg", 0.075}}}},
                    {{"id", "slave"}, {"plugin", "sim_arm"}, {"config", json::object()}},
                    {{"id", "pp"}, {"plugin", "position_position"}, {"config", json::object()}},
                    Parked("target", {0.02, -0.01, 0.01})};
  m["connections"] = WireArms("master", "slave");
  m["connections"].push_back({{"from", "target.measured_cp"}, {"to", "master.servo_cp"}});
  m["connections"].push_back({{"from", "pp.slave_servo_cf"}, {"to", "slave.servo_cf"}});
  m["connections"].push_back({{"from", "pp.master_servo_cf"}, {"to", "master.servo_cf"}, {"delay", 1}});
  m["connections"][2]["delay"] = 1;
  m["connections"][3]["delay"] = 1;
  auto& d = h_.Create(m);
  auto& err = h_.Tap(d, "pp", "tracking_error");
  auto& slave = h_.Tap(d, "slave", "measured_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto errors = testing::Drain<msg::Vector3>(err);
  EXPECT_LT(errors.back().value.norm(), 1e-5);
  // The master's PD to the target and the coupling to the slave share the load: both settle
  // where the target's spring balances nothing else, i.e. at the target.
  EXPECT_LT((testing::Drain<msg::Pose>(slave).back().position - Eigen::Vector3d(0.02, -0.01, 0.01)).norm(), 1e-4);
}

TEST_F(PositionPositionTest, SendsNothingWhileAPositionInputIsStale) {
  json m = testing::DeploymentHarness::Manifest(0.1);
  m["instances"] = {Parked("m", {0.01, 0.0, 0.0}),
                    Parked("s", {0.0, 0.0, 0.0}),
                    {{"id", "pp"}, {"plugin", "position_position"}, {"config", json::object()}}};
  m["connections"] = WireArms("m", "s");
  m["connections"][2]["max_age"] = 0.005;
  m["modes"] = {{"initial", "on"},
                {"sets", {{"on", {"m", "s", "pp"}}, {"off", {"m", "pp"}}}},
                {"schedule", {{{"at", 0.05}, {"mode", "off"}}}}};
  auto& d = h_.Create(m);
  auto& fs = h_.Tap(d, "pp", "slave_servo_cf");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto forces = testing::Drain<msg::Wrench>(fs);
  EXPECT_GE(forces.size(), 50u);
  EXPECT_LE(forces.size(), 56u) << "the arms' servo_cf go stale, so the arms hold";
}

}  // namespace
}  // namespace rsoi
