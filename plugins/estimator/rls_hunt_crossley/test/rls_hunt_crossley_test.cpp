#include <cmath>

#include "estimator_plugin_tests.hpp"

namespace rsoi::estimation::testing {
namespace {

using nlohmann::json;

class RlsHuntCrossleyTest : public EstimatorPluginTest {
 protected:
  RlsHuntCrossleyTest() : EstimatorPluginTest("rls_hunt_crossley") {
    dissertation_config_ = {{"n_estimate", "palpation"}};
  }
};

RSOI_ESTIMATOR_PLUGIN_TESTS(RlsHuntCrossleyTest)

TEST_F(RlsHuntCrossleyTest, ConvergesWithinAFifthOfASecondOnSoftTissueAndTheLump) {
  // Soft tissue, then the lump (k = 9500 N/m^1.5), initial values the soft tissue's.
  // The player's 3 Hz wiggle excites the estimator hard, so its per-tick increments are larger
  // than in a teleoperated palpation; the convergence flag is checked at a looser threshold.
  const auto e = Run({{"k", 5000.0}, {"alternate_k", 9500.0}},
                     {{"convergence_threshold", 0.002}, {"convergence_window_s", 0.05}}, 2.6);
  ASSERT_EQ(e.size(), 2600u);
  const auto onsets = Onsets(e);
  ASSERT_EQ(onsets.size(), 2u);
  EXPECT_EQ(e[0].model, "hunt_crossley");
  EXPECT_EQ(e[0].parameter_names, (std::vector<std::string>{"a0", "k", "lambda", "n", "x0"}));
  EXPECT_EQ(e[0].stiffness, 5000.0);  // the initial value before any contact
  const double truth[2] = {5000.0, 9500.0};
  const std::size_t by[2] = {200, 600};  // ms; the lump's n waits for 2 mm of indentation
  for (std::size_t p = 0; p < 2; ++p) {
    const std::size_t at = onsets[p] + by[p];
    EXPECT_TRUE(e[at].in_contact);
    EXPECT_NEAR(e[at].stiffness, truth[p], 0.05 * truth[p]) << "palpation " << p;
    EXPECT_NEAR(e[at].parameters[3], 1.5, 0.02);
    EXPECT_NEAR(e[at].stiffness_index, e[at].stiffness * std::pow(0.003, e[at].parameters[3]), 1e-9);
    EXPECT_LT(e[at].residual, 0.05);
    EXPECT_FALSE(e[onsets[p]].converged);
    bool converged = false;
    for (std::size_t i = onsets[p]; i <= onsets[p] + 700; ++i) converged = converged || e[i].converged;
    EXPECT_TRUE(converged) << "palpation " << p;
  }
}

TEST_F(RlsHuntCrossleyTest, TheSessionCarriesTheNThePreviousPalpationEndedWithAndNothingElse) {
  // Two identical noise-free palpations. With n per palpation (the dissertation's) the first ends
  // with n1; with the session's n (default) the first is fitted at the initial n and the second
  // at n1, from the same re-initialised state otherwise.
  const auto own = Run({{"noise_n", 0.0}}, {{"n_estimate", "palpation"}}, 2.6);
  const auto session = Run({{"noise_n", 0.0}}, json::object(), 2.6);
  const auto onsets = Onsets(own);
  ASSERT_EQ(onsets.size(), 2u);
  ASSERT_EQ(Onsets(session), onsets);
  std::size_t release = onsets[0];
  while (own[release + 1].in_contact) ++release;
  const double n1 = own[release].parameters[3];
  EXPECT_NE(n1, 1.5);
  for (std::size_t i = onsets[0]; i < onsets[0] + 300; ++i) EXPECT_EQ(session[i].parameters[3], 1.5) << i;
  for (std::size_t i = onsets[1]; i < onsets[1] + 300; ++i) EXPECT_EQ(session[i].parameters[3], n1) << i;
  EXPECT_NEAR(session[onsets[1] + 300].stiffness_index, session[onsets[0] + 300].stiffness_index,
              0.002 * session[onsets[0] + 300].stiffness_index);
}

TEST_F(RlsHuntCrossleyTest, TheLocationIsTheContactPointOrWhereTheEstimateLastChanged) {
  // "contact" (default, the dissertation's palpated point) stays where contact began; "measured"
  // starts there, follows the tool while the estimate changes and stays once it is held.
  const auto contact = Run(json::object(), json::object(), 1.3);
  const auto measured = Run(json::object(), {{"location", "measured"}}, 1.3);
  const auto onsets = Onsets(contact);
  ASSERT_EQ(onsets.size(), 1u);
  std::size_t end = onsets[0];
  while (end + 1 < contact.size() && contact[end + 1].in_contact) ++end;
  EXPECT_EQ(measured[onsets[0]].contact_location, contact[onsets[0]].contact_location);
  bool moved = false;
  for (std::size_t i = onsets[0]; i <= end; ++i) {
    EXPECT_EQ(contact[i].contact_location, contact[onsets[0]].contact_location) << i;
    const bool changed = measured[i].stiffness_index != measured[i - 1].stiffness_index;
    if (i > onsets[0] && !changed) {
      EXPECT_EQ(measured[i].contact_location, measured[i - 1].contact_location) << i;
    }
    moved = moved || measured[i].contact_location != contact[i].contact_location;
  }
  EXPECT_TRUE(moved) << "the player's tool moves during the palpation";
}

TEST_F(RlsHuntCrossleyTest, AnInitialNOutsideItsRangeIsRefusedAtConfigure) {
  const std::string e = ConfigureError({{"initial", {{"n", 4.0}}}});
  EXPECT_NE(e.find("/instances/1/config/initial: expected n inside n_range [0.500000, 3.000000], got 4.000000"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace rsoi::estimation::testing
