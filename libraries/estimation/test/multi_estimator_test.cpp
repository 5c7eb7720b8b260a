#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "rsoi/estimation/adaptive_identification.hpp"
#include "rsoi/estimation/multi_estimator.hpp"

namespace rsoi::estimation {
namespace {

// x = 2 mm + 1 mm sin(2 pi 2 t), f = b xdot + k x + 3 mN noise, 1 kHz.
Indentation Sample(int i, double b, double k, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 0.003);
  const double t = 1e-3 * i;
  Indentation s;
  s.x = 0.002 + 0.001 * std::sin(4 * M_PI * t);
  s.xdot = 0.001 * 4 * M_PI * std::cos(4 * M_PI * t);
  s.f = b * s.xdot + k * s.x + noise(rng);
  return s;
}

TEST(MultiEstimator, TheDefaultGridIsTheDissertations7913Candidates) {
  MultiEstimator me;
  me.Configure({});
  EXPECT_EQ(me.candidates(), 7913);
  double p[2];
  me.Parameters(p);
  EXPECT_EQ(p[0], 0.0);  // nearest to the initial (0, 0)
  EXPECT_EQ(p[1], 0.0);
}

TEST(MultiEstimator, SwitchesToTheCandidateThatExplainsTheForce) {
  MultiEstimator me;
  me.Configure({});
  std::mt19937_64 rng(5);
  double p[2];
  int settled = -1;
  for (int i = 0; i < 1000; ++i) {
    (void)me.Update(Sample(i, 25.0, 2000.0, rng));  // a grid point
    me.Parameters(p);
    const bool right = p[0] == 25.0 && p[1] == 2000.0;
    if (!right) settled = -1;
    if (right && settled < 0) settled = i;
  }
  EXPECT_GE(settled, 0);
  EXPECT_LE(settled, 100) << settled;
  me.Reset();
  me.Parameters(p);
  EXPECT_EQ(p[1], 0.0);
}

TEST(MultiEstimator, OffGridTheNearestCandidateWins) {
  MultiEstimatorSettings s;
  s.damping = {0.0, 10.0, 11};
  s.stiffness = {0.0, 1000.0, 101};
  MultiEstimator me;
  me.Configure(s);
  std::mt19937_64 rng(6);
  for (int i = 0; i < 1000; ++i) (void)me.Update(Sample(i, 5.2, 303.0, rng));
  double p[2];
  me.Parameters(p);
  EXPECT_NEAR(p[0], 5.0, 1.0 + 1e-9);
  EXPECT_NEAR(p[1], 300.0, 1e-9);
}

TEST(MultiEstimator, AnEmptyGridIsRefused) {
  MultiEstimatorSettings s;
  s.stiffness.count = 0;
  MultiEstimator me;
  EXPECT_THROW(me.Configure(s), std::invalid_argument);
}

TEST(AdaptiveIdentification, ConvergesWithTheDefaultGain) {
  AdaptiveIdentification ai;
  ai.Configure({});
  std::mt19937_64 rng(7);
  double p[2];
  int settled = -1;
  for (int i = 0; i < 3000; ++i) {
    (void)ai.Update(Sample(i, 5.0, 300.0, rng));
    ai.Parameters(p);
    const bool within = std::abs(p[1] - 300.0) < 15.0;
    if (!within) settled = -1;
    if (within && settled < 0) settled = i;
  }
  EXPECT_GE(settled, 0);
  EXPECT_LE(settled, 2000) << settled;
  EXPECT_NEAR(p[0], 5.0, 1.5);
  ai.Reset();
  ai.Parameters(p);
  EXPECT_EQ(p[1], 0.0);
}

TEST(AdaptiveIdentification, TheGainMustBePositiveDefinite) {
  AdaptiveIdentificationSettings s;
  s.gain << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3 and -1
  AdaptiveIdentification ai;
  EXPECT_THROW(ai.Configure(s), std::invalid_argument);
  s.gain << 1.0, 0.5, 0.0, 1.0;
  EXPECT_THROW(ai.Configure(s), std::invalid_argument);
}

}  // namespace
}  // namespace rsoi::estimation
