#include "rsoi/teleoperation/discrete.hpp"

#include <gtest/gtest.h>

namespace rsoi::teleoperation {
namespace {

TEST(FilteredDerivative, ConvergesToTheSlopeOfARamp) {
  FilteredDerivative d;
  d.Configure(0.001, 0.002);
  d.Reset(Eigen::Vector3d::Zero());
  Eigen::Vector3d y;
  for (int k = 1; k <= 100; ++k) y = d.Step(Eigen::Vector3d(0.5, -2.0, 0.0) * (k * 0.001));
  EXPECT_NEAR(y.x(), 0.5, 1e-9);
  EXPECT_NEAR(y.y(), -2.0, 1e-9);
}

TEST(TeleopLaw, ControllerTwoRendersTheEstimateAlongTheAxisAndCancelsTheToolForce) {
  LawSettings s;
  s.kind = ControllerKind::kII;
  s.alpha = 0.9;
  s.beta = 1.0;
  s.gamma = 0.25;
  TeleopLaw law;
  law.Configure(s, 0.001);
  LawInput in;
  in.master_position = {0.001, 0.0, -0.004};
  in.slave_position = {0.0, 0.0, -0.003};
  in.tool_force = {0.0, 0.0, 1.5};
  in.env_stiffness_n_per_m = 500.0;
  law.Reset(in);
  const LawOutput out = law.Step(in);  // at rest: no acceleration or velocity terms
  // slave: Cs e - (1 - gamma) f_tool; master: Zhat_e ((x_s - x_m).d) d + f_tool with d = -z.
  const Eigen::Vector3d e(0.001, 0.0, -0.001);
  EXPECT_LT((out.slave_force - (400.0 * e - 0.75 * in.tool_force)).norm(), 1e-12);
  EXPECT_LT((out.master_force - (Eigen::Vector3d(0.0, 0.0, 500.0 * 0.001) + in.tool_force)).norm(), 1e-12);
  EXPECT_LT((out.tracking_error - e).norm(), 1e-15);
}

// The discrete 1 kHz loop (the plugins' defaults: tau = 5 ms, 2 N s/m on the master for
// Controller II) against the continuous verdicts, at the points the plugin tests run.
bool DiscreteStable(ControllerKind kind, double alpha, double beta, bool hand) {
  const Plant plant;
  const LawSettings law{kind, plant, alpha, beta, 0.03, false, 0.005, kind == ControllerKind::kII ? 2.0 : 0.0};
  return SpectralRadius(DiscreteLoopPoles(law, plant, 0.9, 0.001, hand)) < 1.0;
}
bool ContinuousStable(ControllerKind kind, double alpha, double beta, bool hand) {
  const Plant plant;
  const Loop l = MakeLoop(kind, plant, {alpha, beta, 0.9, 0.03}, false);
  return RouthHurwitz(hand ? l.CharacteristicPolynomialWithOperator(plant.Zh()) : l.CharacteristicPolynomial()).stable;
}

TEST(DiscreteLoop, ControllerTwoAtPerfectMassEstimatesIsStableWithTheHandBothWays) {
  EXPECT_TRUE(ContinuousStable(ControllerKind::kII, 1.0, 1.0, true));
  EXPECT_TRUE(DiscreteStable(ControllerKind::kII, 1.0, 1.0, true));
}

TEST(DiscreteLoop, ControllerOneWhereTheAnalysisSaysUnstableIsUnstableAt1kHz) {
  // alpha beta > 1 makes the s^4 coefficient negative.
  EXPECT_FALSE(ContinuousStable(ControllerKind::kI, 0.9, 1.3, true));
  EXPECT_FALSE(DiscreteStable(ControllerKind::kI, 0.9, 1.3, true));
  EXPECT_TRUE(ContinuousStable(ControllerKind::kI, 0.9, 0.7, true));
  EXPECT_TRUE(DiscreteStable(ControllerKind::kI, 0.9, 0.7, true));
}

// What the continuous analysis misses: with the operator off, the master's uncancelled mass is
// (1 - alpha) M_m, and the acceleration estimate's lag turns alpha M_m a_m into negative damping.
TEST(DiscreteLoop, WithTheOperatorOffControllerTwoNeedsMoreThanTheContinuousAnalysisSays) {
  EXPECT_TRUE(ContinuousStable(ControllerKind::kII, 1.0, 1.0, false));
  EXPECT_FALSE(DiscreteStable(ControllerKind::kII, 1.0, 1.0, false));
}

}  // namespace
}  // namespace rsoi::teleoperation
