#include "rsoi/teleoperation/polynomial.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "rsoi/teleoperation/four_channel.hpp"

namespace rsoi::teleoperation {
namespace {

TEST(Polynomial, MultipliesAddsAndEvaluates) {
  const Polynomial p = Polynomial({1.0, 1.0}) * Polynomial({2.0, 1.0});  // (s + 1)(s + 2)
  EXPECT_EQ(p.degree(), 2);
  EXPECT_DOUBLE_EQ(p[0], 2.0);
  EXPECT_DOUBLE_EQ(p[1], 3.0);
  EXPECT_DOUBLE_EQ(p[2], 1.0);
  const std::complex<double> v = p({0.0, 1.0});  // (j + 1)(j + 2) = 1 + 3j
  EXPECT_NEAR(v.real(), 1.0, 1e-15);
  EXPECT_NEAR(v.imag(), 3.0, 1e-15);
  EXPECT_EQ((p - p).degree(), 0);
  EXPECT_TRUE((p - p).IsZero());
}

TEST(Polynomial, DropsLeadingTermsThatCancel) {
  const double m = 0.075 * 0.136;
  const Polynomial p({1.0, 2.0, 3.0, 4.0, m - (1.0 * 0.075) * (1.0 * 0.136)});
  EXPECT_EQ(p.degree(), 3);
}

TEST(Polynomial, RootsAreTheCompanionMatrixEigenvalues) {
  // (s + 1)(s^2 + 2s + 5): roots -1, -1 +- 2j.
  const Polynomial p = Polynomial({1.0, 1.0}) * Polynomial({5.0, 2.0, 1.0});
  Eigen::VectorXcd r = p.Roots();
  ASSERT_EQ(r.size(), 3);
  std::sort(r.data(), r.data() + 3, [](auto a, auto b) { return a.imag() < b.imag(); });
  EXPECT_NEAR(std::abs(r[0] - std::complex<double>(-1.0, -2.0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(r[1] - std::complex<double>(-1.0, 0.0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(r[2] - std::complex<double>(-1.0, 2.0)), 0.0, 1e-12);
  EXPECT_NEAR(LargestRealPart(p), -1.0, 1e-12);
}

TEST(RouthHurwitz, CountsRightHalfPlaneRootsAsSignChanges) {
  EXPECT_TRUE(RouthHurwitz(Polynomial({1.0, 3.0, 3.0, 1.0})).stable);  // (s + 1)^3
  // s^3 + s^2 + 2 s + 8 = (s + 2)(s^2 - s + 4): two roots at 0.5 +- 1.94j.
  const RouthResult r = RouthHurwitz(Polynomial({8.0, 2.0, 1.0, 1.0}));
  EXPECT_FALSE(r.stable);
  EXPECT_EQ(r.sign_changes, 2);
  ASSERT_EQ(r.first_column.size(), 4);
  EXPECT_DOUBLE_EQ(r.first_column[2], -6.0);  // (1*2 - 1*8) / 1
}

TEST(RouthHurwitz, AZeroInTheFirstColumnIsNotStable) {
  // s^3 + s^2 + s + 1 = (s + 1)(s^2 + 1): roots on the imaginary axis.
  const RouthResult r = RouthHurwitz(Polynomial({1.0, 1.0, 1.0, 1.0}));
  EXPECT_FALSE(r.stable);
  EXPECT_TRUE(r.zero_in_first_column);
  EXPECT_FALSE(RouthHurwitz(Polynomial({0.0, 1.0, 1.0})).stable);  // a root at s = 0
  EXPECT_TRUE(RouthHurwitz(Polynomial::Constant(2.0)).stable);
}

// The analytic test: Routh-Hurwitz and the sign of the largest real part of the
// closed-loop poles (Eigen) agree at every point of a grid, for both controllers, in contact
// (operator off) and in free space with the operator's hand.
TEST(RouthHurwitz, AgreesWithTheLargestRealPartOfThePolesOverTheGrid) {
  const Plant plant;
  int points = 0, stable = 0;
  for (ControllerKind kind : {ControllerKind::kI, ControllerKind::kII}) {
    for (double alpha = 0.3; alpha <= 1.2001; alpha += 0.02) {
      for (double beta = 0.3; beta <= 1.6001; beta += 0.02) {
        for (double gamma : {0.0, 0.03, 1.0}) {
          const Estimates e{alpha, beta, 0.9, gamma};
          const Polynomial contact = MakeLoop(kind, plant, e).CharacteristicPolynomial();
          const Polynomial free = MakeLoop(kind, FreeSpace(plant), e).CharacteristicPolynomialWithOperator(plant.Zh());
          for (const Polynomial& p : {contact, free}) {
            const bool routh = RouthHurwitz(p).stable;
            ASSERT_EQ(routh, LargestRealPart(p) < 0.0) << "alpha " << alpha << " beta " << beta << " gamma " << gamma
                                                       << " largest real part " << LargestRealPart(p);
            ++points;
            stable += routh ? 1 : 0;
          }
        }
      }
    }
  }
  // Both verdicts occur, so the agreement is not the trivial one.
  EXPECT_GT(stable, points / 10);
  EXPECT_LT(stable, points - points / 10);
}

}  // namespace
}  // namespace rsoi::teleoperation
