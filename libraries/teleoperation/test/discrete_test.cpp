#include "rsoi/teleoperation/discrete.hpp"

#include <cmath>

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

// The discrete 1 kHz loop (the plugins' defaults: tau = 5 ms; for Controller II the master
// damping C'_m, 2 N s/m on every axis plus 2 zeta sqrt(alpha M_m Khat_e) along the axis, zeta = 1)
// against the continuous verdicts of the same controller.
const MasterDamping kPluginDamping{2.0, 1.0};

bool DiscreteStable(ControllerKind kind, double alpha, double beta, bool hand, const Plant& plant = {},
                    MasterDamping damping = kPluginDamping) {
  if (kind == ControllerKind::kI) damping = {};
  const LawSettings law{kind, plant, alpha, beta, 0.03, false, 0.005, damping};
  return SpectralRadius(DiscreteLoopPoles(law, plant, 0.9, 0.001, hand)) < 1.0;
}
bool ContinuousStable(ControllerKind kind, double alpha, double beta, bool hand, const Plant& plant = {},
                      MasterDamping damping = kPluginDamping) {
  const double b = damping.AlongAxis(alpha, plant.master_mass_kg, 0.9 * plant.env_stiffness_n_per_m);
  const Loop l = MakeLoop(kind, plant, {alpha, beta, 0.9, 0.03}, false, b);
  return RouthHurwitz(hand ? l.CharacteristicPolynomialWithOperator(plant.Zh()) : l.CharacteristicPolynomial()).stable;
}

TEST(TeleopLaw, ControllerTwoDampsTheMasterOnEveryAxisAndMoreAlongThePushAxis) {
  LawSettings s;
  s.kind = ControllerKind::kII;
  s.alpha = 0.81;
  s.master_damping = {2.0, 1.0};
  TeleopLaw law;
  law.Configure(s, 0.001);
  LawInput in;
  in.master_velocity = {0.1, 0.0, -0.2};
  in.slave_velocity = in.master_velocity;  // no relative motion: Zhat_e's damping adds nothing
  in.env_stiffness_n_per_m = 400.0;
  law.Reset(in);
  const LawOutput out = law.Step(in);  // constant velocity: no acceleration terms
  // b_k = 2 sqrt(0.81 * 0.075 * 400) = 2 * 4.93 = 9.86 N s/m along d = -z.
  const double bk = 2.0 * std::sqrt(0.81 * 0.075 * 400.0);
  const Eigen::Vector3d expected =
      0.81 * 0.5 * in.master_velocity - 2.0 * in.master_velocity - bk * Eigen::Vector3d(0.0, 0.0, -0.2);
  EXPECT_LT((out.master_force - expected).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(MasterDamping({2.0, 1.0}).AlongAxis(0.81, 0.075, 400.0), 2.0 + bk);
  EXPECT_DOUBLE_EQ(MasterDamping({2.0, 1.0}).AlongAxis(0.81, 0.075, 0.0), 2.0);  // free space: the floor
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

// What the continuous analysis misses: with the operator off, the acceleration estimate's lag
// turns alpha M_m a_m into negative damping on the rendered spring. The 2 N s/m floor alone does
// not pay for it (the continuous loop with the same damping is stable, the 1 kHz one is not).
TEST(DiscreteLoop, WithTheOperatorOffTheDampingFloorAloneLeavesControllerTwoUnstableAt1kHz) {
  const MasterDamping floor_only{2.0, 0.0};
  EXPECT_TRUE(ContinuousStable(ControllerKind::kII, 1.0, 1.0, false, {}, floor_only));
  EXPECT_FALSE(DiscreteStable(ControllerKind::kII, 1.0, 1.0, false, {}, floor_only));
  EXPECT_TRUE(DiscreteStable(ControllerKind::kII, 1.0, 1.0, false));
}

// With the plugins' C'_m the 1 kHz loop is stable wherever the continuous analysis says so, with
// the operator off and with the hand, over a coarse grid of the box and up to the plugin's
// stiffness clamp (5000 N/m).
TEST(DiscreteLoop, ControllerTwoWithThePluginsDampingAgreesWithTheContinuousVerdictOverTheBox) {
  for (double ke : {530.0, 5000.0}) {
    Plant plant;
    plant.env_stiffness_n_per_m = ke;
    for (double alpha : {0.6, 0.7, 0.8, 0.9, 1.0}) {
      for (double beta : {0.6, 0.8, 1.0, 1.2, 1.4}) {
        for (bool hand : {false, true}) {
          const bool c = ContinuousStable(ControllerKind::kII, alpha, beta, hand, plant);
          EXPECT_TRUE(c) << ke << " " << alpha << " " << beta << " " << hand;
          EXPECT_EQ(DiscreteStable(ControllerKind::kII, alpha, beta, hand, plant), c)
              << ke << " " << alpha << " " << beta << " " << hand;
        }
      }
    }
  }
}

}  // namespace
}  // namespace rsoi::teleoperation
