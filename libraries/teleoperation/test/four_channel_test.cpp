#include "rsoi/teleoperation/four_channel.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace rsoi::teleoperation {
namespace {

// The dissertation's plant: pure masses (no damping), PD controllers, a spring environment.
Plant PureMasses() {
  Plant p;
  p.master_damping_ns_per_m = p.slave_damping_ns_per_m = 0.0;
  return p;
}

TEST(ControllerI, PerfectEstimatesAndFullCancellationAreTransparent) {
  const Loop l = ControllerI(Plant{}, {1.0, 1.0, 1.0, 0.0});
  for (double w : {0.1, 3.0, 50.0, 2000.0}) {
    EXPECT_NEAR(std::abs(l.PositionTracking().AtFrequency(w) - 1.0), 0.0, 1e-9) << w;
    EXPECT_NEAR(std::abs(l.ForceTracking().AtFrequency(w) - 1.0), 0.0, 1e-9) << w;
    // The operator feels the environment: X_h / F_h = 1 / Z_e.
    EXPECT_NEAR(std::abs(l.Admittance().AtFrequency(w) * l.ze({0.0, w}) - 1.0), 0.0, 1e-9) << w;
  }
}

TEST(ControllerII, PerfectEstimatesRenderTheEnvironmentForAnyGamma) {
  for (double gamma : {0.0, 0.4, 1.0}) {
    const Loop l = ControllerII(Plant{}, {1.0, 1.0, 1.0, gamma});
    for (double w : {0.1, 3.0, 50.0, 2000.0}) {
      EXPECT_NEAR(std::abs(l.Admittance().AtFrequency(w) * l.ze({0.0, w}) - 1.0), 0.0, 1e-9) << gamma << " " << w;
    }
  }
}

// (3.40) with the slave force gain gamma written out (the extraction of the text lost it):
//   a4 = Mm Ms - am Mm bt Ms, a3 = (1-am) Mm Ds + (1-bt) Ms Dm,
//   a2 = (1-am) Mm Ps + (1-bt) Ms Pm + (gamma Mm + bt Ms) Ke, a1 = (gamma Dm + Ds) Ke, a0 = (gamma Pm + Ps) Ke.
TEST(ControllerI, CharacteristicPolynomialHasTheCoefficientsOf340) {
  const Plant p = PureMasses();
  const double am = 0.8, bt = 1.2, g = 0.03;
  const Polynomial d = ControllerI(p, {am, bt, 0.9, g}).CharacteristicPolynomial();
  const double mm = p.master_mass_kg, ms = p.slave_mass_kg, ke = p.env_stiffness_n_per_m;
  const double dm = p.master_kd_ns_per_m, pm = p.master_kp_n_per_m, ds = p.slave_kd_ns_per_m, ps = p.slave_kp_n_per_m;
  ASSERT_EQ(d.degree(), 4);
  EXPECT_NEAR(d[4], mm * ms * (1.0 - am * bt), 1e-15);
  EXPECT_NEAR(d[3], (1.0 - am) * mm * ds + (1.0 - bt) * ms * dm, 1e-12);
  EXPECT_NEAR(d[2], (1.0 - am) * mm * ps + (1.0 - bt) * ms * pm + (g * mm + bt * ms) * ke, 1e-9);
  EXPECT_NEAR(d[1], (g * dm + ds) * ke, 1e-9);
  EXPECT_NEAR(d[0], (g * pm + ps) * ke, 1e-7);
}

// Controller II: D = ((1-am) Mm s^2 + dl Ke)(Ms s^2 + Ds s + Ps + gamma Ke) + (1-dl) Ke (bt Ms s^2 + Ds s + Ps).
TEST(ControllerII, CharacteristicPolynomialMatchesTheHandDerivedOne) {
  const Plant p = PureMasses();
  const double am = 0.7, bt = 0.9, dl = 0.9, g = 0.2;
  const Polynomial d = ControllerII(p, {am, bt, dl, g}).CharacteristicPolynomial();
  const double mm = p.master_mass_kg, ms = p.slave_mass_kg, ke = p.env_stiffness_n_per_m;
  const double ds = p.slave_kd_ns_per_m, ps = p.slave_kp_n_per_m;
  EXPECT_NEAR(d[4], (1.0 - am) * mm * ms, 1e-15);
  EXPECT_NEAR(d[3], (1.0 - am) * mm * ds, 1e-12);
  EXPECT_NEAR(d[2], (1.0 - am) * mm * (ps + g * ke) + dl * ke * ms + (1.0 - dl) * ke * bt * ms, 1e-9);
  EXPECT_NEAR(d[1], ke * ds, 1e-9);
  EXPECT_NEAR(d[0], dl * ke * (ps + g * ke) + (1.0 - dl) * ke * ps, 1e-7);
}

// Bode magnitudes against hand-derived values. Position tracking (both controllers, C3 = 0):
// T = (bt Ms s^2 + Ds s + Ps) / (Ms s^2 + Ds s + Ps + gamma Ke); at s = 0 it is Ps / (Ps + gamma Ke).
TEST(Tracking, BodeMagnitudesEqualHandDerivedValues) {
  const Plant p = PureMasses();
  const double bt = 1.4, g = 1.0, w = 20.0;
  const Loop l = ControllerI(p, {0.9, bt, 0.9, g});
  const double ms = p.slave_mass_kg, ds = p.slave_kd_ns_per_m, ps = p.slave_kp_n_per_m, ke = p.env_stiffness_n_per_m;
  const std::complex<double> num(ps - bt * ms * w * w, ds * w), den(ps + g * ke - ms * w * w, ds * w);
  EXPECT_NEAR(std::abs(l.PositionTracking().AtFrequency(w)), std::abs(num / den), 1e-12);
  EXPECT_NEAR(20.0 * std::log10(std::abs(l.PositionTracking().AtFrequency(1e-6))),
              20.0 * std::log10(ps / (ps + g * ke)), 1e-9);
  EXPECT_NEAR(20.0 * std::log10(ps / (ps + g * ke)), -7.33, 0.01);  // 400 / 930
  // Controller II's force tracking at s = 0: F_e / F_h = Ke (Ps) / D(0).
  const Loop l2 = ControllerII(p, {0.9, bt, 0.9, g});
  const double d0 = 0.9 * ke * (ps + g * ke) + 0.1 * ke * ps;
  EXPECT_NEAR(std::abs(l2.ForceTracking().AtFrequency(1e-7)), ke * ps / d0, 1e-9);
}

// 3.43: in free space Controller I without the master PD has two poles at s = 0 (pure masses).
TEST(ControllerI, WithoutTheMasterPdIsNotBiboStableInFreeSpace) {
  const Rational y = ControllerI(FreeSpace(PureMasses()), {0.9, 0.95, 0.9, 0.03}, false).Admittance();
  int at_origin = 0;
  for (const auto& r : y.den.Roots()) at_origin += std::abs(r) < 1e-9 ? 1 : 0;
  EXPECT_EQ(at_origin, 2);
  EXPECT_NE(y.num[0], 0.0);  // not cancelled: Ps
  EXPECT_FALSE(RouthHurwitz(y.den).stable);
}

}  // namespace
}  // namespace rsoi::teleoperation
