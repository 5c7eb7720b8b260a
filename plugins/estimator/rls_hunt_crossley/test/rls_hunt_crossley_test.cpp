#include <cmath>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

class RlsHuntCrossleyTest : public ::testing::Test {
 protected:
  // test_palpation_player (a palpation every 1.3 s, contact from about 0.24 s to 1.1 s of each)
  // -> rls_hunt_crossley(config).
  std::vector<msg::TissueEstimate> Run(const json& player, const json& config, double duration) {
    json m = testing::DeploymentHarness::Manifest(duration);
    m["instances"] = {{{"id", "player"}, {"plugin", "test_palpation_player"}, {"config", player}},
                      {{"id", "hc"}, {"plugin", "rls_hunt_crossley"}, {"config", config}}};
    m["connections"] = json::array();
    for (const char* port : {"position", "velocity", "force", "contact"}) {
      m["connections"].push_back({{"from", std::string("player.") + port}, {"to", std::string("hc.") + port}});
    }
    auto& d = h_.Create(m);
    auto& tap = h_.Tap(d, "hc", "estimate");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    return testing::Drain<msg::TissueEstimate>(tap);
  }
  // The onset of each palpation; the contact rule can chatter for a tick or two on noise right
  // at onset (each time the estimator restarts), so onsets less than 50 ms apart count as one,
  // the last.
  static std::vector<std::size_t> Onsets(const std::vector<msg::TissueEstimate>& e) {
    std::vector<std::size_t> onsets;
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (!e[i].in_contact || (i > 0 && e[i - 1].in_contact)) continue;
      if (!onsets.empty() && i - onsets.back() < 50) onsets.back() = i;
      else onsets.push_back(i);
    }
    return onsets;
  }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(RlsHuntCrossleyTest, ConvergesWithinAFifthOfASecondAndHoldsTheEstimateAfterRelease) {
  // Soft tissue, initial values at the soft tissue's (the library's tests show why they must be near).
  const auto e = Run({{"k", 5000.0}, {"alternate_k", 5000.0}}, json::object(), 2.6);
  ASSERT_EQ(e.size(), 2600u);
  const auto onsets = Onsets(e);
  ASSERT_EQ(onsets.size(), 2u);
  EXPECT_EQ(e[0].model, "hunt_crossley");
  EXPECT_EQ(e[0].parameter_names, (std::vector<std::string>{"a0", "k", "lambda", "n", "x0"}));
  EXPECT_FALSE(e[0].in_contact);
  EXPECT_EQ(e[0].stiffness, 5000.0);  // the initial value before any contact
  const double truth[2] = {5000.0, 5000.0};
  for (std::size_t p = 0; p < 2; ++p) {
    const std::size_t at = onsets[p] + 200;  // 0.2 s into the palpation
    EXPECT_TRUE(e[at].in_contact);
    EXPECT_NEAR(e[at].stiffness, truth[p], 0.05 * truth[p]) << "palpation " << p;
    EXPECT_NEAR(e[at].parameters[3], 1.5, 0.02);
    EXPECT_NEAR(e[at].stiffness_index, e[at].stiffness * std::pow(0.003, e[at].parameters[3]), 1e-9);
    EXPECT_FALSE(e[onsets[p]].converged);
    bool converged = false;
    for (std::size_t i = onsets[p]; i < onsets[p] + 400; ++i) converged = converged || e[i].converged;
    EXPECT_TRUE(converged) << "palpation " << p;
    EXPECT_LT(e[at].residual, 0.05);
    EXPECT_NEAR(e[at].contact_location.z(), -e[onsets[p]].parameters[4] * 0.0 - 0.0004, 0.0003);
    EXPECT_EQ(e[at].contact_location, e[onsets[p]].contact_location);  // fixed at onset
  }
  // After the first release: the last estimate held, out of contact.
  std::size_t release = onsets[0];
  while (e[release].in_contact) ++release;
  EXPECT_FALSE(e[release + 10].in_contact);
  EXPECT_EQ(e[release + 10].stiffness, e[release - 1].stiffness);
  EXPECT_EQ(e[release + 10].contact_location, e[release - 1].contact_location);
  for (const auto& s : e) {
    for (double q : s.parameters) ASSERT_TRUE(std::isfinite(q));
    ASSERT_TRUE(std::isfinite(s.stiffness) && std::isfinite(s.stiffness_index) && std::isfinite(s.residual));
  }
}

TEST_F(RlsHuntCrossleyTest, ReInitialisesAtRelease) {
  // Noise-free identical palpations: with re-initialisation both give the same estimates.
  const auto e = Run({{"noise_n", 0.0}}, json::object(), 2.6);
  const auto onsets = Onsets(e);
  ASSERT_EQ(onsets.size(), 2u);
  for (std::size_t i = 0; i < 400; ++i) {
    const auto& a = e[onsets[0] + i];
    const auto& b = e[onsets[1] + i];
    ASSERT_TRUE(a.in_contact && b.in_contact) << i;
    for (std::size_t j = 0; j < a.parameters.size(); ++j) {
      ASSERT_NEAR(a.parameters[j], b.parameters[j], 1e-6 * (1.0 + std::abs(a.parameters[j]))) << i << " " << j;
    }
    ASSERT_EQ(a.converged, b.converged) << i;
  }
}

TEST_F(RlsHuntCrossleyTest, NonFiniteInputIsSkippedAndNeverReachesTheOutput) {
  const auto e = Run({{"nan_from_s", 0.5}, {"nan_to_s", 0.55}}, json::object(), 1.3);
  ASSERT_EQ(e.size(), 1300u);
  // NaN positions from tick 500 to 549: the estimate is held, in contact, and finite.
  for (std::size_t i = 500; i < 550; ++i) {
    EXPECT_TRUE(e[i].in_contact);
    EXPECT_EQ(e[i].parameters, e[499].parameters) << i;
  }
  for (const auto& s : e) {
    for (double q : s.parameters) ASSERT_TRUE(std::isfinite(q));
    ASSERT_TRUE(std::isfinite(s.stiffness) && std::isfinite(s.residual));
  }
  EXPECT_NEAR(e[900].stiffness, 5000.0, 250.0);  // and it carries on afterwards
}

}  // namespace
}  // namespace rsoi
