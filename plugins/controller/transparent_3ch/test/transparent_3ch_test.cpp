// Controller I on the simulated testbed at 1 kHz (sim clock): tracking in free space and in
// contact at a point the analysis calls stable, divergence caught by the runtime at a point it
// calls unstable, stale inputs and bad config.
#include <algorithm>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"
#include "teleop_testbed.hpp"

namespace rsoi {
namespace {

using nlohmann::json;
using testing::teleop::Testbed;

class Transparent3chTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(Transparent3chTest, TheSlaveTracksTheMasterInFreeSpace) {
  auto& d = h_.Create(Testbed("transparent_3ch", {{"alpha", 0.9}, {"beta", 0.7}}, {-0.02, 0.01, 0.01}, 1.5));
  auto& err = h_.Tap(d, "ctl", "tracking_error");
  auto& slave = h_.Tap(d, "slave", "measured_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(d.FindInstance("ctl")->stats().errors, 0u) << d.FindInstance("ctl")->stats().last_error;
  EXPECT_LT(testing::Drain<msg::Vector3>(err).back().value.norm(), 1e-4);
  EXPECT_LT((testing::Drain<msg::Pose>(slave).back().position - Eigen::Vector3d(-0.02, 0.01, 0.01)).norm(), 2e-3);
}

// In contact the operator feels the measured force (C2 = 1): the master's command balances the
// tool force, and the slave's force controller cancels 97 % of it.
TEST_F(Transparent3chTest, PalpatesStablyWhereTheAnalysisSaysStable) {
  auto& d = h_.Create(Testbed("transparent_3ch", {{"alpha", 0.9}, {"beta", 0.7}}, {-0.035, 0.0, -0.015}, 2.0));
  auto& err = h_.Tap(d, "ctl", "tracking_error");
  auto& force = h_.Tap(d, "sensor", "wrench");
  auto& master = h_.Tap(d, "ctl", "master_servo_cf");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(d.FindInstance("ctl")->stats().errors, 0u) << d.FindInstance("ctl")->stats().last_error;
  const auto f = testing::Drain<msg::Wrench>(force);
  EXPECT_GT(f.back().force.z(), 0.5);  // the slave indents the soft hill
  EXPECT_LT(testing::Drain<msg::Vector3>(err).back().value.norm(), 5e-4);
  EXPECT_NEAR(testing::Drain<msg::Wrench>(master).back().force.z(), f.back().force.z(), 0.05 * f.back().force.z());
}

// alpha = 1, beta = 1.8 in free space with the hand on the master: the analysis (condition 2)
// and the discrete 1 kHz loop both say unstable (continuous poles up to +193 1/s; discrete
// spectral radius 1.017). The oscillation grows until sim_arm's force limit bounds it (the arm
// reports every limited step as busy); the error never settles as at a stable point. With a
// tracking-error limit below that oscillation the controller stops itself: the instance goes
// to error, sends nothing more, and both arms hold while the rest of the deployment runs on.
TEST_F(Transparent3chTest, DivergesWhereTheAnalysisSaysUnstableBoundedByTheArmsLimits) {
  auto& d = h_.Create(Testbed("transparent_3ch", {{"alpha", 1.0}, {"beta", 1.8}}, {-0.02, 0.01, 0.01}, 2.0));
  auto& err = h_.Tap(d, "ctl", "tracking_error");
  auto& state = h_.Tap(d, "slave", "operating_state");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(d.FindInstance("ctl")->stats().errors, 0u);
  const auto errors = testing::Drain<msg::Vector3>(err);
  ASSERT_GE(errors.size(), 1990u);
  double late = 0.0;
  for (std::size_t k = 1500; k < errors.size(); ++k) late = std::max(late, errors[k].value.norm());
  EXPECT_GT(late, 1e-3) << "a stable point settles to 1e-4 (TheSlaveTracksTheMasterInFreeSpace)";
  int limited = 0;
  for (const auto& s : testing::Drain<msg::OperatingState>(state)) limited += s.is_busy ? 1 : 0;
  EXPECT_GT(limited, 100) << "sim_arm's force limit bounds the oscillation";
}

TEST_F(Transparent3chTest, StopsItselfWhenTheTrackingErrorPassesItsLimit) {
  auto& d = h_.Create(Testbed("transparent_3ch", {{"alpha", 1.0}, {"beta", 1.8}, {"max_tracking_error_m", 0.002}},
                              {-0.02, 0.01, 0.01}, 2.0));
  auto& err = h_.Tap(d, "ctl", "tracking_error");
  auto& slave = h_.Tap(d, "slave", "measured_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);  // not critical: the deployment survives
  const auto* ctl = d.FindInstance("ctl");
  EXPECT_EQ(ctl->stats().errors, 1u);
  EXPECT_NE(ctl->stats().last_error.find("loop diverging at t="), std::string::npos) << ctl->stats().last_error;
  EXPECT_NE(ctl->stats().last_error.find("exceeds max_tracking_error_m 0.0020 m (alpha 1.00, beta 1.80)"),
            std::string::npos)
      << ctl->stats().last_error;
  EXPECT_LT(testing::Drain<msg::Vector3>(err).size(), 1900u) << "stopped before the end of the run";
  const auto positions = testing::Drain<msg::Pose>(slave);
  ASSERT_EQ(positions.size(), 2000u);
  EXPECT_EQ(positions.back().position, positions[positions.size() - 200].position) << "the slave holds";
  EXPECT_EQ(d.FindInstance("slave")->stats().errors, 0u);
}

TEST_F(Transparent3chTest, SendsNothingWhileAnInputIsStale) {
  json m = Testbed("transparent_3ch", json::object(), {-0.035, 0.0, 0.0}, 0.1);
  m["modes"] = {{"initial", "on"},
                {"sets",
                 {{"on", {"target", "master", "slave", "phantom", "sensor", "ctl"}},
                  {"off", {"target", "master", "phantom", "sensor", "ctl"}}}},
                {"schedule", {{{"at", 0.05}, {"mode", "off"}}}}};
  auto& d = h_.Create(m);
  auto& fs = h_.Tap(d, "ctl", "slave_servo_cf");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto forces = testing::Drain<msg::Wrench>(fs);
  EXPECT_GE(forces.size(), 48u);
  EXPECT_LE(forces.size(), 56u) << "the arms' servo_cf go stale, so the arms hold";
}

TEST_F(Transparent3chTest, RefusesAnAccelerationFilterFasterThanTheLoop) {
  auto& d = h_.Create(Testbed("transparent_3ch", {{"acceleration_filter_s", 0.0001}}, {0.0, 0.0, 0.0}, 0.1));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  EXPECT_NE(d.FindInstance("ctl")->stats().last_error.find("/instances/5/config/acceleration_filter_s: expected at "
                                                           "least half the trigger period (0.001000 s), got 0.000100"),
            std::string::npos)
      << d.FindInstance("ctl")->stats().last_error;
}

}  // namespace
}  // namespace rsoi
