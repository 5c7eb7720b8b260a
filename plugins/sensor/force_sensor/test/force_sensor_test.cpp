#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

// A clean sensor: no noise, bias or quantisation, so its output is the truth.
const json kClean = {{"noise_std_n", {0, 0, 0}}, {"resolution_n", 0}};
// The same with the dissertation's product rule.
const json kCleanProduct = {{"noise_std_n", {0, 0, 0}}, {"resolution_n", 0}, {"contact_rule", "product"}};

// Rising edges of the contact flag.
int Episodes(const std::vector<msg::ContactEvent>& c) {
  int n = 0;
  for (std::size_t k = 0; k < c.size(); ++k) n += c[k].in_contact && (k == 0 || !c[k - 1].in_contact) ? 1 : 0;
  return n;
}

class ForceSensorTest : public ::testing::Test {
 protected:
  struct Trace {
    std::vector<msg::Wrench> wrench;
    std::vector<msg::ContactEvent> contact;
  };
  // signal_source (shape, amplitude, offset) -> force_sensor(config), optionally with a parked
  // mock robot as tool_pose.
  Trace Run(const json& signal, const json& config, double duration, const json& tip = nullptr) {
    json m = testing::DeploymentHarness::Manifest(duration);
    m["instances"] = {{{"id", "src"}, {"plugin", "signal_source"}, {"config", signal}},
                      {{"id", "ft"}, {"plugin", "force_sensor"}, {"config", config}}};
    m["connections"] = {{{"from", "src.wrench"}, {"to", "ft.truth"}}};
    if (!tip.is_null()) {
      m["instances"].push_back({{"id", "arm"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", tip}}}});
      m["connections"].push_back({{"from", "arm.measured_cp"}, {"to", "ft.tool_pose"}});
    }
    auto& d = h_.Create(m);
    auto& w = h_.Tap(d, "ft", "wrench");
    auto& c = h_.Tap(d, "ft", "contact");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    return {testing::Drain<msg::Wrench>(w), testing::Drain<msg::ContactEvent>(c)};
  }
  static json Ramp(double rate_n_per_s, int axis = 2) {
    json a = {0, 0, 0};
    a[static_cast<std::size_t>(axis)] = rate_n_per_s;
    return {{"shape", "ramp"}, {"amplitude", a}, {"offset", {0, 0, 0}}};
  }
  static json Constant(double fz) { return {{"shape", "constant"}, {"amplitude", {0, 0, 0}}, {"offset", {0, 0, fz}}}; }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(ForceSensorTest, ContactFiresExactlyWhenTheProductCrosses0002) {
  const Trace t = Run(Ramp(0.5), kCleanProduct, 0.2);  // f = 0.5 N/s * t; sqrt(0.002) N is reached near 89 ms
  ASSERT_EQ(t.wrench.size(), 200u);
  std::size_t onset = 0;
  for (std::size_t k = 1; k < t.wrench.size(); ++k) {
    const double product = t.wrench[k - 1].force.z() * t.wrench[k].force.z();
    EXPECT_EQ(t.contact[k].in_contact, product > 0.002) << k << ": product " << product;
    if (onset == 0 && t.contact[k].in_contact) onset = k;
  }
  ASSERT_GT(onset, 1u);
  EXPECT_LE(t.wrench[onset - 2].force.z() * t.wrench[onset - 1].force.z(), 0.002);
  EXPECT_GT(t.wrench[onset - 1].force.z() * t.wrench[onset].force.z(), 0.002);
  EXPECT_NEAR(t.wrench[onset].force.z(), std::sqrt(0.002), 0.001);
  EXPECT_FALSE(t.contact[0].in_contact);
}

TEST_F(ForceSensorTest, TheContactRuleIsStrict) {
  json cfg = kCleanProduct;
  cfg["contact_threshold_n2"] = 0.0625;  // 0.25^2, exact in binary
  for (const auto& c : Run(Constant(0.25), cfg, 0.01).contact) EXPECT_FALSE(c.in_contact);
  const Trace above = Run(Constant(0.2501), cfg, 0.01);
  EXPECT_FALSE(above.contact[0].in_contact);  // no previous sample yet
  EXPECT_TRUE(above.contact[1].in_contact);
  EXPECT_DOUBLE_EQ(above.contact[1].normal_force, 0.2501);
}

// A ramp of 0.05 N/s through the contact threshold, up from 0 and down from 0.1 N, with the
// sensor's default noise (3 mN) and quantisation (1/320 N): the force lingers about 0.1 s within a
// noise standard deviation of the threshold, where the product rule flickers.
TEST_F(ForceSensorTest, HysteresisGivesOneContactEpisodeOnANoisyRampWhereTheProductRuleChatters) {
  const json up = Ramp(0.05);
  const json down = {{"shape", "ramp"}, {"amplitude", {0, 0, -0.05}}, {"offset", {0, 0, 0.1}}};
  const json product = {{"contact_rule", "product"}, {"seed", 11}};
  const json hysteresis = {{"seed", 11}};  // the default rule
  const int product_up = Episodes(Run(up, product, 2.0).contact);
  const int product_down = Episodes(Run(down, product, 2.0).contact);
  const Trace h_up = Run(up, hysteresis, 2.0);
  const Trace h_down = Run(down, hysteresis, 2.0);
  std::printf("contact episodes on a noisy ramp: product rule %d up, %d down; hysteresis %d up, %d down\n", product_up,
              product_down, Episodes(h_up.contact), Episodes(h_down.contact));
  EXPECT_GT(product_up, 1);
  EXPECT_GT(product_down, 1);
  EXPECT_EQ(Episodes(h_up.contact), 1);
  EXPECT_EQ(Episodes(h_down.contact), 1);
  EXPECT_TRUE(h_up.contact.back().in_contact);
  EXPECT_FALSE(h_down.contact.back().in_contact);
  // Onset near 0.045 N on the way up; release near 0.02 N on the way down.
  for (std::size_t k = 1; k < h_up.contact.size(); ++k) {
    if (h_up.contact[k].in_contact && !h_up.contact[k - 1].in_contact) {
      EXPECT_NEAR(static_cast<double>(k) * 1e-3 * 0.05, 0.045, 0.012);
    }
  }
  for (std::size_t k = 1; k < h_down.contact.size(); ++k) {
    if (!h_down.contact[k].in_contact && h_down.contact[k - 1].in_contact) {
      EXPECT_NEAR(0.1 - static_cast<double>(k) * 1e-3 * 0.05, 0.02, 0.012);
    }
  }
}

TEST_F(ForceSensorTest, HysteresisNeedsTheDebounceSamplesBeyondTheThreshold) {
  json cfg = kClean;
  cfg["contact_debounce_samples"] = 5;
  const Trace t = Run(Constant(0.05), cfg, 0.01);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_FALSE(t.contact[k].in_contact) << k;
  EXPECT_TRUE(t.contact[4].in_contact) << "the fifth sample above the threshold";
}

TEST_F(ForceSensorTest, AReleaseThresholdNotBelowTheOnsetIsRefused) {
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {{{"id", "src"}, {"plugin", "signal_source"}, {"config", Constant(0.0)}},
                    {{"id", "ft"}, {"plugin", "force_sensor"}, {"config", {{"contact_off_n", 0.05}}}}};
  m["connections"] = {{{"from", "src.wrench"}, {"to", "ft.truth"}}};
  auto& d = h_.Create(m);
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  const std::string error = d.FindInstance("ft")->stats().last_error;
  EXPECT_NE(error.find("contact_off_n: expected a force below contact_on_n (0.045000 N), got 0.050000 N"),
            std::string::npos)
      << error;
}

TEST_F(ForceSensorTest, PalpationAxisSelectsTheForceComponent) {
  json cfg = kClean;
  cfg["palpation_axis"] = {2, 0, 0};
  EXPECT_TRUE(Run(Ramp(1.0, 0), cfg, 0.1).contact.back().in_contact);
  EXPECT_FALSE(Run(Ramp(1.0, 2), cfg, 0.1).contact.back().in_contact);
}

TEST_F(ForceSensorTest, ContactLocationIsTheToolPositionAtOnset) {
  const Trace t = Run(Constant(1.0), kClean, 0.01, {0.01, 0.02, 0.03});
  EXPECT_TRUE(t.contact.back().in_contact);
  EXPECT_EQ(t.contact.back().location, Eigen::Vector3d(0.01, 0.02, 0.03));
}

TEST_F(ForceSensorTest, BiasNoiseAndResolutionAreNano17Like) {
  const json cfg = {
      {"bias_n", {0.05, 0, 0}}, {"noise_std_n", {0.01, 0.01, 0.01}}, {"resolution_n", 0.003125}, {"seed", 3}};
  const Trace a = Run(Constant(1.0), cfg, 1.0);
  const Trace b = Run(Constant(1.0), cfg, 1.0);
  double sum = 0;
  double sq = 0;
  for (std::size_t k = 0; k < a.wrench.size(); ++k) {
    const Eigen::Vector3d f = a.wrench[k].force;
    EXPECT_EQ(f, b.wrench[k].force);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(f[i] / 0.003125, std::round(f[i] / 0.003125), 1e-9);
    sum += f.x();
    sq += f.x() * f.x();
  }
  const double n = static_cast<double>(a.wrench.size());
  EXPECT_NEAR(sum / n, 0.05, 0.002);
  EXPECT_NEAR(std::sqrt(sq / n - (sum / n) * (sum / n)), 0.01, 0.0015);
}

TEST_F(ForceSensorTest, SaturatesAtTheRange) {
  EXPECT_EQ(Run(Constant(40.0), kClean, 0.005).wrench.back().force.z(), 17.0);
}

TEST_F(ForceSensorTest, StaleTruthReadsAsNoLoadAndEndsContact) {
  json m = testing::DeploymentHarness::Manifest(0.1);
  m["instances"] = {
      {{"id", "src"}, {"plugin", "signal_source"}, {"config", Constant(1.0)}},
      {{"id", "ft"}, {"plugin", "force_sensor"}, {"config", {{"bias_n", {0, 0, 0.01}}, {"noise_std_n", {0, 0, 0}}}}}};
  m["connections"] = {{{"from", "src.wrench"}, {"to", "ft.truth"}, {"max_age", 0.005}}};
  m["modes"] = {{"initial", "on"},
                {"sets", {{"on", {"src"}}, {"off", json::array()}}},
                {"schedule", {{{"at", 0.05}, {"mode", "off"}}}}};
  auto& d = h_.Create(m);
  auto& w = h_.Tap(d, "ft", "wrench");
  auto& c = h_.Tap(d, "ft", "contact");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto wrench = testing::Drain<msg::Wrench>(w);
  const auto contact = testing::Drain<msg::ContactEvent>(c);
  ASSERT_EQ(wrench.size(), 100u);
  EXPECT_TRUE(contact[40].in_contact);
  EXPECT_NEAR(wrench[99].force.z(), 0.009375, 1e-12);  // the bias, quantised to 1/320 N
  EXPECT_FALSE(contact[99].in_contact);
}

}  // namespace
}  // namespace rsoi
