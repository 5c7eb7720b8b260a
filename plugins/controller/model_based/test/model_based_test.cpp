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

// The operator lets go of the master in contact: the scripted hand (800 N/m, 10 N s/m on the
// master's external_wrench, no servo_cp) presses the tool 4 mm into the soft hill and holds, then
// a mode change removes it at 2 s, so from then on the loop is condition 3's, operator off.
json OperatorLetsGoInContact(const json& controller_config, double duration_s) {
  json m = Testbed("model_based", controller_config, {0.0, 0.0, 0.0}, duration_s);
  json instances = json::array(), connections = json::array();
  std::vector<std::string> all, without;
  for (auto& i : m["instances"]) {
    if (i["id"] == "target") continue;
    instances.push_back(i);
  }
  instances.push_back({{"id", "hand"},
                       {"plugin", "scripted"},
                       {"config",
                        {{"script",
                          {{{"action", "move"}, {"to", {-0.035, 0.0, -0.014}}, {"duration_s", 0.8}},
                           {{"action", "hold"}, {"duration_s", 10.0}}}}}}});
  for (const auto& i : instances) {
    all.push_back(i["id"]);
    if (i["id"] != "hand") without.push_back(i["id"]);
  }
  for (auto& c : m["connections"]) {
    if (c["from"] != "target.measured_cp") connections.push_back(c);
  }
  connections.push_back({{"from", "hand.hand_wrench"}, {"to", "master.external_wrench"}, {"max_age", 0.002}});
  connections.push_back({{"from", "master.measured_cp"}, {"to", "hand.master_cp"}, {"delay", 1}});
  connections.push_back({{"from", "master.measured_cv"}, {"to", "hand.master_cv"}, {"delay", 1}});
  m["instances"] = instances;
  m["connections"] = connections;
  m["modes"] = {{"initial", "held"},
                {"sets", {{"held", all}, {"let_go", without}}},
                {"schedule", {{{"at", 2.0}, {"mode", "let_go"}}}}};
  return m;
}

double MaxSpeed(const std::vector<msg::Twist>& v, double from_s, double to_s) {
  double most = 0.0;
  for (const auto& t : v) {
    const double s = static_cast<double>(t.header.stamp_ns) * 1e-9;
    if (s >= from_s && s < to_s) most = std::max(most, t.linear.norm());
  }
  return most;
}

struct LetGoRun {
  std::vector<msg::Twist> master_cv;
  std::vector<msg::Pose> master_cp;
  std::vector<msg::Wrench> force;
  std::vector<msg::Vector3> rendered;
  std::uint64_t controller_errors = 0;
};

LetGoRun RunLetGo(testing::DeploymentHarness& h, double master_damping_ratio) {
  auto& d = h.Create(OperatorLetsGoInContact(
      {{"alpha", 1.0}, {"beta", 1.0}, {"environment_scale", 0.9}, {"master_damping_ratio", master_damping_ratio}},
      3.5));
  auto& cv = h.Tap(d, "master", "measured_cv");
  auto& cp = h.Tap(d, "master", "measured_cp");
  auto& force = h.Tap(d, "sensor", "wrench");
  auto& rendered = h.Tap(d, "ctl", "rendered_impedance");
  EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
  LetGoRun r{testing::Drain<msg::Twist>(cv), testing::Drain<msg::Pose>(cp), testing::Drain<msg::Wrench>(force),
             testing::Drain<msg::Vector3>(rendered), d.FindInstance("ctl")->stats().errors};
  return r;
}

// At alpha = beta = 1, delta = 0.9 with the plugin's default master damping: held in contact it
// settles; let go, the tissue pushes both arms back out, and the motion in contact dies out
// (what is left at the surface is the force sensor's noise through C2 = 1: about 1 mm/s).
TEST_F(ModelBasedTest, WhenTheOperatorLetsGoInContactTheLoopStaysBoundedAndDecays) {
  const LetGoRun r = RunLetGo(h_, 1.0);
  EXPECT_EQ(r.controller_errors, 0u);
  ASSERT_GE(r.force.size(), 3400u);
  EXPECT_GT(r.force[1900].force.z(), 0.5);  // held 3 mm in, 0.8 N
  EXPECT_GT(r.rendered[1900].value.x(), 100.0);
  EXPECT_LT(MaxSpeed(r.master_cv, 1.5, 2.0), 1e-3);
  // Let go at 2 s: still in contact for a while, the estimate rendered, the motion decaying.
  EXPECT_GT(r.force[2100].force.z(), 0.05);
  EXPECT_GT(r.rendered[2100].value.x(), 100.0);
  EXPECT_LT(MaxSpeed(r.master_cv, 2.1, 2.2), 0.5 * MaxSpeed(r.master_cv, 2.0, 2.1));
  EXPECT_LT(MaxSpeed(r.master_cv, 2.0, 3.5), 0.08);
  EXPECT_LT(MaxSpeed(r.master_cv, 3.0, 3.5), 5e-3);
  for (const auto& p : r.master_cp) ASSERT_LT(std::abs(p.position.z() + 0.007), 0.008);  // between 1 mm and 15 mm down
}

// The same with only the 2 N s/m floor (master_damping_ratio 0): held by the hand it is stable,
// as the discrete check says; let go in contact, the 1 kHz loop is not (the acceleration
// estimate's lag on the rendered spring): the tool is thrown off the tissue within 20 ms, the
// estimate drops out of contact, and the arms bounce at over 0.1 m/s before free space damps them.
TEST_F(ModelBasedTest, WithOnlyTheDampingFloorTheToolIsThrownOffTheTissueWhenLetGo) {
  const LetGoRun r = RunLetGo(h_, 0.0);
  EXPECT_LT(MaxSpeed(r.master_cv, 1.5, 2.0), 1e-3);
  EXPECT_GT(MaxSpeed(r.master_cv, 2.0, 2.2), 0.1);
  EXPECT_EQ(r.rendered[2030].value.x(), 0.0);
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
