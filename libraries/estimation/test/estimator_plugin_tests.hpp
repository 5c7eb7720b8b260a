#pragma once
// The behaviour every estimator plugin shares, run through whole deployments:
// test_palpation_player (a palpation every 1.3 s, contact from about 0.23 s to 1.1 s of each) ->
// the estimator. RSOI_ESTIMATOR_PLUGIN_TESTS(Fixture) instantiates the shared tests for a fixture
// derived from EstimatorPluginTest that names the plugin.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi::estimation::testing {

class EstimatorPluginTest : public ::testing::Test {
 protected:
  explicit EstimatorPluginTest(std::string plugin) : plugin_(std::move(plugin)) {}

  std::vector<msg::TissueEstimate> Run(const nlohmann::json& player, const nlohmann::json& config, double duration) {
    nlohmann::json m = rsoi::testing::DeploymentHarness::Manifest(duration);
    m["instances"] = {{{"id", "player"}, {"plugin", "test_palpation_player"}, {"config", player}},
                      {{"id", "est"}, {"plugin", plugin_}, {"config", config}}};
    m["connections"] = nlohmann::json::array();
    for (const char* port : {"position", "velocity", "force", "contact"}) {
      m["connections"].push_back({{"from", std::string("player.") + port}, {"to", std::string("est.") + port}});
    }
    auto& d = h_.Create(m);
    auto& tap = h_.Tap(d, "est", "estimate");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    return rsoi::testing::Drain<msg::TissueEstimate>(tap);
  }

  /// The estimator's configure error for `config` (the deployment must refuse to start).
  std::string ConfigureError(const nlohmann::json& config) {
    nlohmann::json m = rsoi::testing::DeploymentHarness::Manifest(0.01);
    m["instances"] = {{{"id", "player"}, {"plugin", "test_palpation_player"}},
                      {{"id", "est"}, {"plugin", plugin_}, {"config", config}}};
    m["connections"] = nlohmann::json::array();
    for (const char* port : {"position", "velocity", "force", "contact"}) {
      m["connections"].push_back({{"from", std::string("player.") + port}, {"to", std::string("est.") + port}});
    }
    auto& d = h_.Create(m);
    EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
    return d.FindInstance("est")->stats().last_error;
  }

  // The onset of each palpation; the contact rule can chatter for a tick or two on noise right
  // at onset (each time the estimator restarts), so onsets less than 50 ms apart count as one,
  // the last.
  static std::vector<std::size_t> Onsets(const std::vector<msg::TissueEstimate>& e) {
    std::vector<std::size_t> onsets;
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (!e[i].in_contact || (i > 0 && e[i - 1].in_contact)) continue;
      if (!onsets.empty() && i - onsets.back() < 50)
        onsets.back() = i;
      else
        onsets.push_back(i);
    }
    return onsets;
  }

  static ::testing::AssertionResult AllFinite(const std::vector<msg::TissueEstimate>& e) {
    for (std::size_t i = 0; i < e.size(); ++i) {
      bool ok = std::isfinite(e[i].stiffness) && std::isfinite(e[i].stiffness_index) && std::isfinite(e[i].residual) &&
                e[i].contact_location.allFinite();
      for (double q : e[i].parameters) ok = ok && std::isfinite(q);
      if (!ok) return ::testing::AssertionFailure() << "a non-finite value in sample " << i;
    }
    return ::testing::AssertionSuccess();
  }

  std::string plugin_;
  /// Config under which the dissertation's behaviour the shared tests check holds: the palpated
  /// point fixed at contact, nothing carried from one palpation into the next (rls_hunt_crossley
  /// turns its session n and its measured location off here).
  nlohmann::json dissertation_config_ = nlohmann::json::object();
  rsoi::testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, rsoi::testing::CurrentTestName()};
};

}  // namespace rsoi::estimation::testing

#define RSOI_ESTIMATOR_PLUGIN_TESTS(Fixture)                                                                      \
  TEST_F(Fixture, PublishesEveryTickAndHoldsTheLastEstimateAfterRelease) {                                        \
    const auto e = Run(nlohmann::json::object(), dissertation_config_, 1.3);                                      \
    ASSERT_EQ(e.size(), 1300u);                                                                                   \
    EXPECT_TRUE(AllFinite(e));                                                                                    \
    EXPECT_FALSE(e[0].in_contact);                                                                                \
    EXPECT_EQ(e[0].parameters.size(), e[0].parameter_names.size());                                               \
    const auto onsets = Onsets(e);                                                                                \
    ASSERT_EQ(onsets.size(), 1u);                                                                                 \
    std::size_t release = onsets[0];                                                                              \
    while (release < e.size() && e[release].in_contact) ++release;                                                \
    ASSERT_LT(release + 10, e.size());                                                                            \
    EXPECT_GT(release - onsets[0], 700u);                                                                         \
    EXPECT_EQ(e[onsets[0] + 300].contact_location, e[onsets[0]].contact_location);                                \
    EXPECT_NEAR(e[onsets[0]].contact_location.z(), -0.0004, 0.0003);                                              \
    EXPECT_FALSE(e[release + 10].in_contact);                                                                     \
    EXPECT_EQ(e[release + 10].parameters, e[release - 1].parameters);                                             \
    EXPECT_EQ(e[release + 10].contact_location, e[release - 1].contact_location);                                 \
  }                                                                                                               \
  TEST_F(Fixture, ReInitialisesAtRelease) {                                                                       \
    /* Noise-free identical palpations: re-initialised at release, both give the same estimates. */               \
    const auto e = Run({{"noise_n", 0.0}}, dissertation_config_, 2.6);                                            \
    const auto onsets = Onsets(e);                                                                                \
    ASSERT_EQ(onsets.size(), 2u);                                                                                 \
    bool changed = false;                                                                                         \
    for (std::size_t i = 0; i < 600; ++i) {                                                                       \
      const auto& a = e[onsets[0] + i];                                                                           \
      const auto& b = e[onsets[1] + i];                                                                           \
      ASSERT_TRUE(a.in_contact&& b.in_contact) << i;                                                              \
      for (std::size_t j = 0; j < a.parameters.size(); ++j) {                                                     \
        ASSERT_NEAR(a.parameters[j], b.parameters[j], 1e-6 * (1.0 + std::abs(a.parameters[j]))) << i << " " << j; \
        changed = changed || a.parameters[j] != e[onsets[0]].parameters[j];                                       \
      }                                                                                                           \
      ASSERT_EQ(a.converged, b.converged) << i;                                                                   \
    }                                                                                                             \
    EXPECT_TRUE(changed) << "the estimate never moved";                                                           \
  }                                                                                                               \
  TEST_F(Fixture, AZeroPalpationAxisIsRefusedAtConfigure) {                                                       \
    EXPECT_NE(ConfigureError({{"palpation_axis", {0, 0, 0}}})                                                     \
                  .find("/instances/1/config/palpation_axis: expected a non-zero vector, got [0, 0, 0]"),         \
              std::string::npos);                                                                                 \
  }                                                                                                               \
  TEST_F(Fixture, NonFiniteInputIsSkippedAndNeverReachesTheOutput) {                                              \
    const auto e = Run({{"nan_from_s", 0.5}, {"nan_to_s", 0.55}}, nlohmann::json::object(), 1.3);                 \
    ASSERT_EQ(e.size(), 1300u);                                                                                   \
    for (std::size_t i = 500; i < 550; ++i) {                                                                     \
      EXPECT_TRUE(e[i].in_contact) << i;                                                                          \
      EXPECT_EQ(e[i].parameters, e[499].parameters) << i;                                                         \
      EXPECT_EQ(e[i].residual, e[499].residual) << i;                                                             \
    }                                                                                                             \
    EXPECT_NE(e[600].residual, e[549].residual) << "it carries on afterwards";                                    \
    EXPECT_TRUE(AllFinite(e));                                                                                    \
  }
