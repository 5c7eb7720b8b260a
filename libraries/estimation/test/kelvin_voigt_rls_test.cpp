#include <random>

#include <gtest/gtest.h>

#include "rsoi/estimation/kelvin_voigt_rls.hpp"

namespace rsoi::estimation {
namespace {

// x = 2 mm + 1 mm sin(2 pi 2 t): f = 5 xdot + 300 x (+ 0.05) with 3 mN noise.
double RunKv(KelvinVoigtRls& kv, bool offset, double* p) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.003);
  int settled = -1;
  for (int i = 0; i < 1000; ++i) {
    const double t = 1e-3 * i;
    Indentation s;
    s.x = 0.002 + 0.001 * std::sin(4 * M_PI * t);
    s.xdot = 0.001 * 4 * M_PI * std::cos(4 * M_PI * t);
    s.f = 5.0 * s.xdot + 300.0 * s.x + (offset ? 0.05 : 0.0) + noise(rng);
    (void)kv.Update(s);
    kv.Parameters(p);
    const bool within = std::abs(p[1] - 300.0) < 15.0;
    if (!within) settled = -1;
    if (within && settled < 0) settled = i;
  }
  return settled;
}

TEST(KelvinVoigtRls, RecoversStiffnessAndDampingFromAppendixADefaults) {
  KelvinVoigtRls kv;
  kv.Configure({});
  double p[3];
  const double settled = RunKv(kv, false, p);
  EXPECT_GE(settled, 0);
  EXPECT_LE(settled, 500);  // measured 404 ms: P0 = 100 I is small for SI regressors of mm and mm/s
  EXPECT_NEAR(p[1], 300.0, 15.0);
  EXPECT_NEAR(p[0], 5.0, 1.0);
  EXPECT_EQ(p[2], 0.0);
  kv.Reset();
  kv.Parameters(p);
  EXPECT_EQ(p[1], 0.0);
}

TEST(KelvinVoigtRls, EstimatesTheOffsetWhenAsked) {
  KelvinVoigtSettings s;
  s.offset = true;
  KelvinVoigtRls kv;
  kv.Configure(s);
  double p[3];
  EXPECT_GE(RunKv(kv, true, p), 0);
  EXPECT_NEAR(p[2], 0.05, 0.01);
}

}  // namespace
}  // namespace rsoi::estimation
