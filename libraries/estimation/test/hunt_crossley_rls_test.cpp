#include <stdexcept>

#include <gtest/gtest.h>

#include "rsoi/estimation/hunt_crossley_rls.hpp"
#include "synthetic_palpation.hpp"

namespace rsoi::estimation {
namespace {

using testing::Palpate;
using testing::Tissue;

// Runs the estimator over a palpation; returns the first sample index from which k stays within
// `tolerance` of the truth to the end (or -1).
struct Outcome {
  int settled = -1;
  double k = 0, n = 0, lambda = 0, x0 = 0, residual = 0;
};
Outcome Estimate(const Tissue& truth, const HuntCrossleySettings& settings, double tolerance, double duration_s = 1.0,
                 double wiggle_m = 0.0005) {
  HuntCrossleyRls hc;
  hc.Configure(settings);
  const auto palpation = Palpate(truth, duration_s, 0.003, 1, wiggle_m);
  Outcome r;
  double p[HuntCrossleyRls::kParameters];
  for (std::size_t i = 0; i < palpation.samples.size(); ++i) {
    const ModelUpdate u = hc.Update(palpation.samples[i]);
    hc.Parameters(p);
    const bool within = std::abs(p[1] - truth.k) <= tolerance * truth.k;
    if (!within) r.settled = -1;
    if (within && r.settled < 0) r.settled = static_cast<int>(i);
    r.residual = std::abs(palpation.samples[i].f - u.f_hat);
  }
  r.k = p[1];
  r.lambda = p[2];
  r.n = p[3];
  r.x0 = p[4];
  return r;
}

TEST(HuntCrossleyRls, ConvergesWithinATenthOfASecondOnSoftTissue) {
  const Outcome r = Estimate({}, {}, 0.05);
  EXPECT_GE(r.settled, 0);
  EXPECT_LE(r.settled, 100) << "k settled within 5% only after " << r.settled << " ms";
  EXPECT_NEAR(r.n, 1.5, 0.01);
  EXPECT_NEAR(r.lambda, 50000.0, 5000.0);
  EXPECT_LT(r.residual, 0.02);
}

TEST(HuntCrossleyRls, ConvergesOnTheLumpFromInitialValuesNearIt) {
  Tissue lump;
  lump.k = 9500.0;
  lump.lambda = 95000.0;
  HuntCrossleySettings s;
  s.k = 9000.0;
  s.lambda = 90000.0;
  const Outcome r = Estimate(lump, s, 0.05);
  EXPECT_GE(r.settled, 0);
  EXPECT_LE(r.settled, 200) << "k settled within 5% only after " << r.settled << " ms";
  EXPECT_NEAR(r.n, 1.5, 0.02);
}

TEST(HuntCrossleyRls, ConvergesOnTheLumpFromTheSoftTissueInitialValuesOnceDeepEnough) {
  Tissue lump;
  lump.k = 9500.0;
  lump.lambda = 95000.0;
  const Outcome r = Estimate(lump, {}, 0.05);
  EXPECT_GE(r.settled, 0);
  EXPECT_LE(r.settled, 600) << "k settled within 5% only after " << r.settled << " ms";
  EXPECT_NEAR(r.n, 1.5, 0.02);
}

TEST(HuntCrossleyRls, AWarmStartFromTheOffsetFitReachesTheLumpFromTheSoftTissueInitialValuesAtOnce) {
  Tissue lump;
  lump.k = 9500.0;
  lump.lambda = 95000.0;
  HuntCrossleySettings s;
  s.warm_start = true;
  const Outcome r = Estimate(lump, s, 0.05);
  // Within 5 % from the end of the 50-sample fit (without the warm start: up to 600 ms, above).
  EXPECT_GE(r.settled, 0);
  EXPECT_LE(r.settled, 60) << "k settled within 5% only after " << r.settled << " ms";
  EXPECT_NEAR(r.n, 1.5, 0.02);
}

// The known weakness of the coupled estimators (Diolaiti 2005; Yamamoto 2011 2.5.1: "the initial
// values have to be close to the true ones"): from the soft-tissue initial values the lump's
// higher k is first explained by a lower n (Gamma2 fits log k_true/k_0 into n), and over the
// narrow depth range a forgetting factor of 0.98 remembers the pair (k, n) never recovers. Hence
// the default min_log_depth_m of 2 mm.
TEST(HuntCrossleyRls, WithGamma2FromTheStartTheLumpIsExplainedByALowerN) {
  Tissue lump;
  lump.k = 9500.0;
  lump.lambda = 95000.0;
  HuntCrossleySettings s;
  s.min_log_depth_m = 0.0005;
  const Outcome r = Estimate(lump, s, 0.05);
  EXPECT_LT(r.settled, 0);
  EXPECT_LT(r.n, 1.45);
  EXPECT_LT(r.residual, 0.05);  // and yet the force is fitted well
}

TEST(HuntCrossleyRls, WithoutOffsetCompensationTheDetectionDepthBiasesK) {
  HuntCrossleySettings s;
  s.compensate_contact_offset = false;
  const Outcome r = Estimate({}, s, 0.05);
  // The dissertation's model alone: a0 cannot stand in for x0, k stays biased low for long
  // (measured: within 5% only after 429 ms, against 100 ms with the compensation).
  EXPECT_TRUE(r.settled < 0 || r.settled > 200) << r.settled;
  EXPECT_LT(r.k, 0.98 * 5000.0);
}

TEST(HuntCrossleyRls, TheOffsetIsTheDepthAtDetection) {
  const auto palpation = Palpate({}, 0.5);
  const Outcome r = Estimate({}, {}, 0.05, 0.5);
  EXPECT_NEAR(r.x0, palpation.true_offset, 0.05e-3);
}

TEST(HuntCrossleyRls, GuardsTheLogarithmsAndSkipsWithoutIndentation) {
  HuntCrossleySettings s;
  s.compensate_contact_offset = false;
  HuntCrossleyRls hc;
  hc.Configure(s);
  double p[HuntCrossleyRls::kParameters];
  hc.Parameters(p);
  const double k0 = p[1];
  Indentation at_surface;  // x = 0: nothing to learn
  at_surface.f = 0.3;
  const ModelUpdate u = hc.Update(at_surface);
  EXPECT_EQ(hc.skips().not_indented, 1u);
  EXPECT_EQ(u.relative_increment, 0.0);
  Indentation shallow;  // indented but less than the log depth: Gamma1 only
  shallow.x = 0.001;
  shallow.f = 0.02;
  (void)hc.Update(shallow);
  EXPECT_EQ(hc.skips().log_guard, 1u);
  Indentation pulling;  // force below the offset: log argument <= 0
  pulling.x = 0.004;
  pulling.f = -1.0;
  (void)hc.Update(pulling);
  EXPECT_EQ(hc.skips().log_guard, 2u);
  hc.Parameters(p);
  for (double q : p) EXPECT_TRUE(std::isfinite(q));
  hc.Reset();
  hc.Parameters(p);
  EXPECT_DOUBLE_EQ(p[1], k0);
  EXPECT_DOUBLE_EQ(p[3], 1.5);
}

TEST(HuntCrossleyRls, UnitsAreSIAtTheBoundary) {
  HuntCrossleySettings s;
  s.k = 5000.0;  // N/m^1.5 = 5 N/cm^1.5
  HuntCrossleyRls hc;
  hc.Configure(s);
  EXPECT_NEAR(hc.Stiffness(), 5000.0, 1e-9);
  EXPECT_NEAR(hc.StiffnessIndex(0.003), 5000.0 * std::pow(0.003, 1.5), 1e-12);
}

TEST(HuntCrossleyRls, BadSettingsAreRefused) {
  HuntCrossleySettings s;
  s.beta1 = 1.5;
  HuntCrossleyRls hc;
  EXPECT_THROW(hc.Configure(s), std::invalid_argument);
  s = {};
  s.n = 5.0;
  EXPECT_THROW(hc.Configure(s), std::invalid_argument);
}

}  // namespace
}  // namespace rsoi::estimation
