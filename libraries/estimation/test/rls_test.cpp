#include <random>

#include <gtest/gtest.h>

#include "rsoi/estimation/convergence.hpp"
#include "rsoi/estimation/input_guard.hpp"
#include "rsoi/estimation/rls.hpp"

namespace rsoi::estimation {
namespace {

TEST(Rls, RecoversALinearModelFromNoisyData) {
  Rls<2> rls;
  rls.Configure(1.0, Eigen::Vector2d::Zero(), 100.0);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int i = 0; i < 2000; ++i) {
    const double t = 1e-3 * i;
    const Eigen::Vector2d phi(std::sin(7 * t), 1.0 + std::cos(3 * t));
    rls.Update(phi, phi.dot(Eigen::Vector2d(2.0, -0.5)) + noise(rng));
  }
  EXPECT_NEAR(rls.theta()[0], 2.0, 0.01);
  EXPECT_NEAR(rls.theta()[1], -0.5, 0.01);
}

TEST(Rls, ForgettingTracksAParameterChange) {
  Rls<1> remembering;
  Rls<1> forgetting;
  remembering.Configure(1.0, Eigen::Matrix<double, 1, 1>(0.0), 100.0);
  forgetting.Configure(0.98, Eigen::Matrix<double, 1, 1>(0.0), 100.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Matrix<double, 1, 1> phi(1.0 + 0.5 * std::sin(0.01 * i));
    const double truth = i < 1000 ? 1.0 : 3.0;
    remembering.Update(phi, truth * phi[0]);
    forgetting.Update(phi, truth * phi[0]);
  }
  EXPECT_NEAR(forgetting.theta()[0], 3.0, 1e-6);
  EXPECT_NEAR(remembering.theta()[0], 2.0, 0.2);  // the average of both halves
}

TEST(Rls, ResetRestoresTheInitialEstimateAndCovariance) {
  Rls<2> rls;
  rls.Configure(0.98, Eigen::Vector2d(1, 2), 100.0);
  rls.Update(Eigen::Vector2d(1, 1), 10.0);
  EXPECT_NE(rls.theta(), Eigen::Vector2d(1, 2));
  rls.Reset();
  EXPECT_EQ(rls.theta(), Eigen::Vector2d(1, 2));
  EXPECT_EQ(rls.covariance(), Eigen::Matrix2d::Identity() * 100.0);
}

TEST(ConvergenceMonitor, ConvergedOnlyAfterAWholeQuietWindow) {
  ConvergenceMonitor m;
  m.Configure(1e-3, 3);
  EXPECT_FALSE(m.Update(1e-4));
  EXPECT_FALSE(m.Update(1e-4));
  EXPECT_TRUE(m.Update(1e-4));
  EXPECT_FALSE(m.Update(2e-3));  // one large step restarts the window
  EXPECT_FALSE(m.Update(1e-4));
  m.Reset();
  EXPECT_FALSE(m.converged());
}

TEST(NonFiniteGuard, CountsEveryRejectionAndAsksForALogLineOncePerInterval) {
  NonFiniteGuard g;
  g.Configure(1'000'000'000);
  EXPECT_TRUE(g.Reject(0));
  EXPECT_FALSE(g.Reject(500'000'000));
  EXPECT_FALSE(g.Reject(999'000'000));
  EXPECT_TRUE(g.Reject(1'000'000'000));
  EXPECT_EQ(g.rejected(), 4u);
  EXPECT_EQ(g.log_lines(), 2u);
}

}  // namespace
}  // namespace rsoi::estimation
