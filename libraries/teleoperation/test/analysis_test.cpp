#include "rsoi/teleoperation/analysis.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

namespace rsoi::teleoperation {
namespace {

// L = K / (s + 1)^3: phase crossover at w = sqrt(3) with |L| = K / 8, so GM = 8 / K; gain
// crossover where (1 + w^2)^(3/2) = K, PM = 180 - 3 atan(w).
TEST(Margins, OfAThirdOrderLagEqualTheTextbookValues) {
  const double k = 2.0;
  const Rational l{Polynomial::Constant(k), Polynomial({1.0, 3.0, 3.0, 1.0})};
  const Eigen::VectorXd w = LogFrequencies(1e-2, 1e3, 4000);
  const Margins m = MarginsOf(l, w);
  EXPECT_NEAR(m.gain_margin, 4.0, 1e-3);
  EXPECT_NEAR(m.phase_crossover_rad_s, std::sqrt(3.0), 1e-3);
  const double wc = std::sqrt(std::pow(k, 2.0 / 3.0) - 1.0);
  EXPECT_NEAR(m.gain_crossover_rad_s, wc, 1e-3);
  EXPECT_NEAR(m.phase_margin_deg, 180.0 - 3.0 * std::atan(wc) * 180.0 / M_PI, 0.05);
  // The Nyquist curve passes -1/GM = -0.25: the radius is at most 0.75.
  const double r = StabilityRadius(l, w);
  EXPECT_LE(r, 0.75 + 1e-6);
  EXPECT_GT(r, 0.5);
}

TEST(Margins, AreInfiniteWhenTheLoopNeverReachesUnityGainOrTheNegativeAxis) {
  const Rational l{Polynomial::Constant(0.5), Polynomial({1.0, 1.0})};  // 0.5 / (s + 1)
  const Margins m = MarginsOf(l, LogFrequencies(1e-2, 1e4, 500));
  EXPECT_TRUE(std::isinf(m.gain_margin));
  EXPECT_TRUE(std::isinf(m.phase_margin_deg));
  EXPECT_NEAR(StabilityRadius(l, LogFrequencies(1e-2, 1e6, 500)), 1.0, 1e-6);  // |1 + L| -> 1 from above
}

TEST(Bode, UnwrapsThePhaseOfADoubleIntegratorChain) {
  // 1 / (s + 1)^4: the phase goes to -360 degrees without jumping back to 0.
  const Bode b =
      BodeOf({Polynomial::Constant(1.0), Polynomial({1.0, 4.0, 6.0, 4.0, 1.0})}, LogFrequencies(1e-2, 1e3, 300));
  EXPECT_NEAR(b.phase_deg[b.phase_deg.size() - 1], -360.0, 1.0);
  EXPECT_NEAR(b.magnitude_db[0], -80.0 * std::log10(std::hypot(1.0, 0.01)), 1e-9);
  EXPECT_NEAR(b.magnitude_db[b.magnitude_db.size() - 1], -240.0, 0.1);
}

SweepSettings Coarse(ControllerKind kind) {
  SweepSettings s;
  s.kind = kind;
  s.delta = 0.9;
  s.gamma = 0.03;
  s.alphas = Range(0.6, 1.0, 0.05);
  s.betas = Range(0.6, 1.4, 0.1);
  return s;
}

// The dissertation's findings on this plant (3.3.1-3.3.2); where ours differ, README.md says how.
TEST(Findings, ControllerTwoIsStableOverTheBoxAndRobustAtAlphaOne) {
  const Sweep two = RunSweep(Coarse(ControllerKind::kII));
  EXPECT_DOUBLE_EQ(two.StableFraction(), 1.0);
  for (const PointResult& p : two.results.back()) {  // alpha = 1
    EXPECT_GT(p.stability_radius, 1.0);
    EXPECT_TRUE(std::isinf(p.margins.gain_margin));
    EXPECT_TRUE(std::isinf(p.margins.phase_margin_deg));
  }
}

// The dissertation's "radius >= 1 with infinite margins for alpha in [0.6, 1]" does not hold for
// the text's Controller II (3.37) when alpha < 1, wherever the loop is broken: the closed loop has
// a mode that only the tiny coupling (1 - delta) K_e damps, near sqrt((Khat_e + beta dK_e) / Dm)
// with Dm = (1 - alpha) M_m, and 1 + L = D / P is small wherever D is.
TEST(Findings, ControllerTwoOfEq337HasARadiusBelowOneAtEveryLoopBreakWhenAlphaIsBelowOne) {
  for (LoopBreak where : {LoopBreak::kCoupling, LoopBreak::kMasterInput, LoopBreak::kSlaveInput,
                          LoopBreak::kForceChannel, LoopBreak::kPositionChannel}) {
    SweepSettings s = Coarse(ControllerKind::kII);
    s.loop_break = where;
    const Sweep two = RunSweep(s);
    for (std::size_t i = 0; i + 1 < two.results.size(); ++i) {  // alpha < 1
      for (const PointResult& p : two.results[i]) {
        ASSERT_TRUE(p.stable);
        EXPECT_LT(p.stability_radius, 0.5) << static_cast<int>(where) << " alpha " << two.settings.alphas[i];
        EXPECT_TRUE(std::isfinite(p.margins.phase_margin_deg)) << static_cast<int>(where);
      }
    }
  }
}

TEST(Findings, ControllerTwoOfEq337HasALightlyDampedMasterModeWhenAlphaIsBelowOne) {
  const Plant plant;
  for (double alpha : {0.6, 0.8, 0.9}) {
    for (double beta : {0.6, 1.0, 1.4}) {
      const Estimates e{alpha, beta, 0.9, 0.03};
      const Mode m = LightestMode(ControllerII(plant, e).CharacteristicPolynomial());
      const double dm = (1.0 - alpha) * plant.master_mass_kg;
      const double expected = std::sqrt((0.9 + 0.1 * beta) * plant.env_stiffness_n_per_m / dm);
      EXPECT_GT(m.damping_ratio, 0.0);
      EXPECT_LT(m.damping_ratio, 0.04) << alpha << " " << beta;
      EXPECT_NEAR(m.frequency_rad_s, expected, 0.03 * expected) << alpha << " " << beta;
    }
  }
}

// On the text's own plant (Z = M s^2: no damping but the slave PD's, the s^3 coefficient of
// (3.45) is Dm Ds) the Routh table (3.45) says more: stable only where gamma (1 - alpha) M_m +
// (beta - 1) M_s > 0, so for beta below about 1 Controller II is not even stable.
TEST(Findings, ControllerTwoOnTheTextsPlantIsStableExactlyWhereEq345Says) {
  const Plant pure = PureMasses(Plant());
  int unstable = 0;
  for (double alpha : {0.6, 0.7, 0.8, 0.9, 0.95}) {
    for (double beta : {0.6, 0.8, 0.9, 0.98, 1.0, 1.1, 1.4}) {
      const Estimates e{alpha, beta, 0.9, 0.03};
      const bool routh = RouthHurwitz(ControllerII(pure, e).CharacteristicPolynomial()).stable;
      EXPECT_EQ(routh, ControllerIIStableByEq345(pure, e)) << alpha << " " << beta;
      EXPECT_EQ(routh, beta >= 1.0) << alpha << " " << beta;
      unstable += routh ? 0 : 1;
    }
  }
  EXPECT_EQ(unstable, 5 * 4);
}

// With the D part of C'_m that the text suggests after (3.45), sized as the plugin sizes it, the
// dissertation's picture comes back over the whole box: radius about 1 (L -> 0 at high
// frequency, so not above it), gain and phase margins infinite.
TEST(Findings, ControllerTwoWithThePluginsMasterDampingHasRadiusAboutOneAndInfiniteMargins) {
  SweepSettings s = Coarse(ControllerKind::kII);
  s.master_damping = {2.0, 1.0};
  const Sweep two = RunSweep(s);
  EXPECT_DOUBLE_EQ(two.StableFraction(), 1.0);
  for (const auto& row : two.results) {
    for (const PointResult& p : row) {
      EXPECT_GT(p.stability_radius, 0.98);
      EXPECT_LT(p.stability_radius, 1.01);
      EXPECT_TRUE(std::isinf(p.margins.gain_margin));
      EXPECT_TRUE(std::isinf(p.margins.phase_margin_deg));
      EXPECT_TRUE(p.free_space_stable);
    }
  }
}

TEST(Findings, ControllerOneHasASmallStableRegionAndARadiusBelowTheDissertationsBound) {
  const Sweep one = RunSweep(Coarse(ControllerKind::kI)), two = RunSweep(Coarse(ControllerKind::kII));
  EXPECT_LT(one.StableFraction(), 0.6);
  EXPECT_GT(one.StableFraction(), 0.0);
  for (std::size_t i = 0; i < one.results.size(); ++i) {
    for (std::size_t j = 0; j < one.results[i].size(); ++j) {
      if (!one.results[i][j].stable) continue;
      EXPECT_LT(one.results[i][j].stability_radius, 0.24);
      EXPECT_GT(two.results[i][j].stability_radius, one.results[i][j].stability_radius);
    }
  }
}

TEST(Findings, OverestimatingTheSlaveMassStabilisesControllerOne) {
  SweepSettings s = Coarse(ControllerKind::kI);
  s.alphas = Range(0.8, 0.8, 0.1);
  s.betas = Range(0.6, 1.2, 0.1);
  const Sweep one = RunSweep(s);
  EXPECT_FALSE(one.results[0].front().stable);  // beta 0.6
  EXPECT_TRUE(one.results[0][5].stable);        // beta 1.1
}

TEST(Findings, ControllerOneTracksForceBetterWhereBothAreStable) {
  const Sweep one = RunSweep(Coarse(ControllerKind::kI)), two = RunSweep(Coarse(ControllerKind::kII));
  double diff = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < one.results.size(); ++i) {
    for (std::size_t j = 0; j < one.results[i].size(); ++j) {
      if (!one.results[i][j].stable || !two.results[i][j].stable) continue;
      diff += two.results[i][j].force_error_n - one.results[i][j].force_error_n;
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  EXPECT_GT(diff / n, 0.0);
}

// The tool writes what the issue asks for: summary.json with both controllers, CSV and PNG.
TEST(AnalysisTool, WritesTheSummaryCsvAndFigures) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / ("rsoi_teleop_analysis_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string cmd =
      std::string(RSOI_TELEOP_ANALYSIS) + " --out " + dir.string() + " --alpha-step 0.05 --beta-step 0.1 > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(dir / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  for (const char* c : {"controller_1", "controller_2"}) {
    for (const char* key : {"stability_radius_min", "stability_radius_max", "stable_fraction", "gain_margin_min",
                            "phase_margin_min_deg"}) {
      EXPECT_TRUE(s.at(c).contains(key)) << c << " " << key;
    }
  }
  EXPECT_GT(s.at("controller_2").at("stability_radius_max").get<double>(), 1.0);  // at alpha = 1
  EXPECT_LT(s.at("controller_1").at("stability_radius_max").get<double>(), 0.24);
  EXPECT_DOUBLE_EQ(s.at("controller_2").at("stable_fraction").get<double>(), 1.0);
  EXPECT_LT(s.at("controller_2").at("stability_radius_alpha_below_1").at("max").get<double>(), 0.45);
  const nlohmann::json& damped = s.at("controller_2_with_master_damping");
  EXPECT_GT(damped.at("stability_radius_min").get<double>(), 0.98);
  EXPECT_TRUE(damped.at("gain_margin_min").is_null());
  EXPECT_TRUE(damped.at("phase_margin_min_deg").is_null());
  const nlohmann::json& why = s.at("controller_2_why_not_radius_1");
  for (const char* b : {"coupling", "master_input", "slave_input", "force_channel", "position_channel"}) {
    EXPECT_LT(why.at("loop_breaks").at(b).at("alpha_below_1").at("max").get<double>(), 0.5) << b;
  }
  EXPECT_DOUBLE_EQ(why.at("closed_loop").at("pure_masses").at("routh_agrees_with_eq_3_45_closed_form").get<double>(),
                   1.0);
  for (const char* c : {"operator_off", "hand_on_master"}) {
    EXPECT_DOUBLE_EQ(s.at("discrete_check").at("controller_2").at(c).at("agreement").get<double>(), 1.0) << c;
    EXPECT_DOUBLE_EQ(s.at("discrete_check").at("controller_2").at(c).at("agreement_with_eq_3_37").get<double>(), 1.0)
        << c;
  }
  for (const char* f : {"stability_maps.png", "fig3_4_position_tracking.png", "fig3_5_force_tracking_alpha.png",
                        "fig3_13_stability_radius.png", "fig3_14_margins_controller_1.png",
                        "fig3_14_margins_controller_2_with_master_damping.png", "sweep_controller_1.csv",
                        "sweep_controller_2_with_master_damping.csv", "bode.csv"}) {
    EXPECT_GT(fs::file_size(dir / f), 1000u) << f;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rsoi::teleoperation
