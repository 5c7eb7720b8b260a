// Controller II on the simulated testbed at 1 kHz (sim clock), with the environment estimate
// live from rls_kelvin_voigt: free space, palpation at alpha = beta = 1 with 90 % of the estimate
// rendered (delta = 0.9), stale inputs, the Hunt-Crossley linearisation and bad config.
#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/teleoperation/controller_component.hpp"
#include "teleop_testbed.hpp"

namespace rsoi {
namespace {

using nlohmann::json;
using testing::teleop::Testbed;

class ModelBasedTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(ModelBasedTest, TheSlaveTracksTheMasterInFreeSpaceAndNothingIsRendered) {
  auto& d = h_.Create(Testbed("model_based", {{"alpha", 1.0}, {"beta", 1.0}}, {-0.02, 0.01, 0.01}, 1.5));
  auto& err = h_.Tap(d, "ctl", "tracking_error");
  auto& rendered = h_.Tap(d, "ctl", "rendered_impedance");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(d.FindInstance("ctl")->stats().errors, 0u) << d.FindInstance("ctl")->stats().last_error;
  EXPECT_LT(testing::Drain<msg::Vector3>(err).back().value.norm(), 1e-4);
  for (const auto& r : testing::Drain<msg::Vector3>(rendered)) ASSERT_EQ(r.value.x(), 0.0);
}

// The point: Controller II at alpha = beta = 1, delta = 0.9 is stable in contact, and
// renders 0.9 of the estimated stiffness while the slave presses the soft hill.
TEST_F(ModelBasedTest, PalpatesStablyAtPerfectMassEstimatesRenderingTheEstimate) {
  auto& d = h_.Create(
      Testbed("model_based", {{"alpha", 1.0}, {"beta", 1.0}, {"environment_scale", 0.9}}, {-0.035, 0.0, -0.015}, 3.0));
  auto& err = h_.Tap(d, "ctl", "tracking_error");
  auto& rendered = h_.Tap(d, "ctl", "rendered_impedance");
  auto& estimate = h_.Tap(d, "estimator", "estimate");
  auto& force = h_.Tap(d, "sensor", "wrench");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(d.FindInstance("ctl")->stats().errors, 0u) << d.FindInstance("ctl")->stats().last_error;
  EXPECT_GT(testing::Drain<msg::Wrench>(force).back().force.z(), 0.5);
  EXPECT_LT(testing::Drain<msg::Vector3>(err).back().value.norm(), 1e-3);
  const auto r = testing::Drain<msg::Vector3>(rendered);
  const auto e = testing::Drain<msg::TissueEstimate>(estimate);
  ASSERT_TRUE(e.back().in_contact);
  EXPECT_GT(r.back().value.x(), 100.0);
  EXPECT_NEAR(r.back().value.x(), 0.9 * e[e.size() - 2].parameters[1], 1e-6);  // k, one tick behind
}

// The same with rls_hunt_crossley: the rendered stiffness is its k (N/m^n) linearised at the
// current indentation, n k x^(n-1) with x = (p_s - contact_location).d + x0, computed from the
// estimate and slave position the controller read (both one tick behind). On this step
// indentation the estimator puts most of the force in its offset a0, so k, and what is
// rendered, is small: the rendering is only as good as the estimate.
TEST_F(ModelBasedTest, RendersTheHuntCrossleyEstimateLinearisedAtTheCurrentIndentation) {
  auto& d = h_.Create(Testbed("model_based", {{"alpha", 1.0}, {"beta", 1.0}, {"environment_scale", 0.9}},
                              {-0.035, 0.0, -0.015}, 3.0, "rls_hunt_crossley"));
  auto& err = h_.Tap(d, "ctl", "tracking_error");
  auto& rendered = h_.Tap(d, "ctl", "rendered_impedance");
  auto& estimate = h_.Tap(d, "estimator", "estimate");
  auto& slave = h_.Tap(d, "slave", "measured_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(d.FindInstance("ctl")->stats().errors, 0u) << d.FindInstance("ctl")->stats().last_error;
  EXPECT_LT(testing::Drain<msg::Vector3>(err).back().value.norm(), 1e-3);
  const auto e = testing::Drain<msg::TissueEstimate>(estimate);
  const auto p = testing::Drain<msg::Pose>(slave);
  const auto r = testing::Drain<msg::Vector3>(rendered);
  const msg::TissueEstimate& used = e[e.size() - 2];
  ASSERT_EQ(used.model, "hunt_crossley");
  ASSERT_TRUE(used.in_contact);
  const double k = used.parameters[1], lambda = used.parameters[2], n = used.parameters[3], x0 = used.parameters[4];
  const double x = used.contact_location.z() - p[p.size() - 2].position.z() + x0;
  ASSERT_GT(x, 0.0);
  EXPECT_GT(r.back().value.x(), 0.0);
  EXPECT_NEAR(r.back().value.x(), 0.9 * n * k * std::pow(x, n - 1.0), 1e-9 * r.back().value.x());
  EXPECT_NEAR(r.back().value.y(), 0.9 * lambda * std::pow(x, n), 1e-9 * r.back().value.y());
}

TEST_F(ModelBasedTest, ClampsTheRenderedStiffnessToItsLimit) {
  auto& d = h_.Create(Testbed("model_based", {{"environment_scale", 0.9}, {"max_environment_stiffness_n_per_m", 50.0}},
                              {-0.035, 0.0, -0.015}, 2.0));
  auto& rendered = h_.Tap(d, "ctl", "rendered_impedance");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(d.FindInstance("ctl")->stats().errors, 0u) << d.FindInstance("ctl")->stats().last_error;
  double most = 0.0;
  for (const auto& r : testing::Drain<msg::Vector3>(rendered)) most = std::max(most, r.value.x());
  EXPECT_EQ(most, 50.0);
}

TEST_F(ModelBasedTest, SendsNothingWhileTheEstimateIsStale) {
  json m = Testbed("model_based", json::object(), {-0.035, 0.0, 0.0}, 0.1);
  std::vector<std::string> all, without;
  for (const auto& i : m["instances"]) {
    all.push_back(i["id"]);
    if (i["id"] != "estimator") without.push_back(i["id"]);
  }
  m["modes"] = {
      {"initial", "on"}, {"sets", {{"on", all}, {"off", without}}}, {"schedule", {{{"at", 0.05}, {"mode", "off"}}}}};
  auto& d = h_.Create(m);
  auto& fs = h_.Tap(d, "ctl", "slave_servo_cf");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto forces = testing::Drain<msg::Wrench>(fs);
  EXPECT_GE(forces.size(), 48u);
  EXPECT_LE(forces.size(), 56u) << "without an environment estimate the arms hold";
}

TEST(ModelBasedEnvironment, LinearisesHuntCrossleyAtTheCurrentIndentation) {
  msg::TissueEstimate e;
  e.model = "hunt_crossley";
  e.parameter_names = {"a0", "k", "lambda", "n", "x0"};
  e.parameters = {0.0, 5000.0, 50000.0, 1.5, 0.0005};
  e.in_contact = true;
  e.contact_location = {0.0, 0.0, -0.010};
  // Pressed 4.5 mm below the contact point: x = 4.5 mm + x0 = 5 mm.
  const auto z = teleoperation::FromTissueEstimate(e, {0.0, 0.0, -0.0145}, {0.0, 0.0, -1.0});
  ASSERT_TRUE(z.valid);
  EXPECT_NEAR(z.stiffness_n_per_m, 1.5 * 5000.0 * std::sqrt(0.005), 1e-9);  // 530 N/m
  EXPECT_NEAR(z.damping_ns_per_m, 50000.0 * std::pow(0.005, 1.5), 1e-9);
  e.in_contact = false;
  EXPECT_EQ(teleoperation::FromTissueEstimate(e, {0.0, 0.0, -0.0145}, {0.0, 0.0, -1.0}).stiffness_n_per_m, 0.0);
  msg::TissueEstimate kv;
  kv.model = "kelvin_voigt";
  kv.parameter_names = {"b", "k", "a0"};
  kv.parameters = {4.0, 300.0, std::nan("")};
  kv.in_contact = true;
  const auto z2 = teleoperation::FromTissueEstimate(kv, {0.0, 0.0, 0.0}, {0.0, 0.0, -1.0});
  EXPECT_TRUE(z2.valid);  // a0 is not used
  EXPECT_EQ(z2.stiffness_n_per_m, 300.0);
  EXPECT_EQ(z2.damping_ns_per_m, 4.0);
  kv.parameters[1] = std::nan("");
  EXPECT_FALSE(teleoperation::FromTissueEstimate(kv, {0.0, 0.0, 0.0}, {0.0, 0.0, -1.0}).valid);
}

TEST_F(ModelBasedTest, RefusesAZeroPalpationAxis) {
  auto& d = h_.Create(Testbed("model_based", {{"palpation_axis", {0, 0, 0}}}, {0.0, 0.0, 0.0}, 0.1));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  EXPECT_NE(d.FindInstance("ctl")->stats().last_error.find(
                "/instances/5/config/palpation_axis: expected a non-zero direction, got [0, 0, 0]"),
            std::string::npos)
      << d.FindInstance("ctl")->stats().last_error;
}

}  // namespace
}  // namespace rsoi
