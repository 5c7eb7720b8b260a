#pragma once
/// @file
/// Frequency-domain analysis of a four-channel loop (Yamamoto 2011, 3.3): Bode data, stability
/// radius min_w |1 + L(jw)| (3.54), gain and phase margins, averaged tracking errors, and sweeps of
/// all of them over a grid of estimate accuracies (alpha, beta).

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "rsoi/teleoperation/four_channel.hpp"

namespace rsoi::teleoperation {

/// n logarithmically spaced frequencies from lo to hi (rad/s).
Eigen::VectorXd LogFrequencies(double lo_rad_s, double hi_rad_s, int n);

struct Bode {
  Eigen::VectorXd omega_rad_s;
  Eigen::VectorXd magnitude_db;
  Eigen::VectorXd phase_deg;  ///< unwrapped along the frequency grid, starting in (-180, 180]
};
Bode BodeOf(const Rational& t, const Eigen::VectorXd& omega_rad_s);

/// min over the grid of |1 + L(jw)|.
double StabilityRadius(const Rational& open_loop, const Eigen::VectorXd& omega_rad_s);

struct Margins {
  static constexpr double kInfinite = std::numeric_limits<double>::infinity();
  double gain_margin = kInfinite;       ///< smallest 1/|L| where L crosses the negative real axis
  double phase_margin_deg = kInfinite;  ///< smallest 180 + arg L where |L| crosses 1
  double gain_crossover_rad_s = 0.0;    ///< where the phase margin is taken (0 if none)
  double phase_crossover_rad_s = 0.0;   ///< where the gain margin is taken (0 if none)
};
/// Crossings found on the grid and located by linear interpolation in log frequency.
Margins MarginsOf(const Rational& open_loop, const Eigen::VectorXd& omega_rad_s);

/// Mean over the band of amplitude * |1 - T(jw)|: the error of tracking a sinusoid of that
/// amplitude, averaged over log-spaced frequencies (the dissertation's "averaged tracking error").
double AveragedTrackingError(const Rational& t, const Eigen::VectorXd& band_rad_s, double amplitude);

/// The least damped root of a characteristic polynomial: damping ratio -Re(s)/|s| (negative when
/// unstable) and natural frequency |s|.
struct Mode {
  double damping_ratio = std::numeric_limits<double>::infinity();
  double frequency_rad_s = 0.0;
};
Mode LightestMode(const Polynomial& characteristic);

/// The dissertation's plant: Z_m = M_m s^2, Z_s = M_s s^2 (no physical damping; (3.40), (3.45)).
Plant PureMasses(Plant plant);

/// Condition 3 for Controller II in closed form, from the text's Routh table (3.45) (pure masses,
/// alpha < 1, delta < 1): its first column is Dm Ms, Dm Ds, R31 = Dm (Ps + gamma Ke) + (Mhat_s - Ms)
/// dKe, R41 = Ds Ke dKe (gamma Dm + Mhat_s - Ms) / R31, (Ps + gamma Khat_e) Ke with Dm = (1 - alpha)
/// M_m, dKe = (1 - delta) K_e; so the loop is stable exactly when both R31 > 0 and
/// gamma (1 - alpha) M_m + (beta - 1) M_s > 0: the slave mass must be overestimated.
bool ControllerIIStableByEq345(const Plant& plant, const Estimates& e);

/// What the sweep computes at one (alpha, beta).
struct PointResult {
  bool stable = false;             ///< condition 3: Routh-Hurwitz of the operator-off loop in contact
  bool free_space_stable = false;  ///< condition 2: with the operator's hand Z_h on the master, Z_e = 0
  double stability_radius = 0.0;
  Margins margins;
  double position_error_m = 0.0;
  double force_error_n = 0.0;
};

struct SweepSettings {
  ControllerKind kind = ControllerKind::kI;
  Plant plant;
  double delta = 0.9;
  double gamma = 0.0;
  /// Controller I's master PD C_m; 3.2.3 removes it (D_m = P_m = 0) to relax (3.41) to (3.42).
  bool master_pd = false;
  /// Controller II's added master damping C'_m (none: the text's 3.37), sized at Khat_e = delta K_e
  /// in contact and at Khat_e = 0 in free space, as the plugins do.
  MasterDamping master_damping;
  /// Where L is taken (the coupling: Figure 3.3's one loop between master and slave).
  LoopBreak loop_break = LoopBreak::kCoupling;
  Eigen::VectorXd alphas;
  Eigen::VectorXd betas;
  Eigen::VectorXd omega_rad_s = LogFrequencies(1e-2, 1e5, 1500);  ///< radius and margins
  Eigen::VectorXd band_rad_s = LogFrequencies(1.0, 100.0, 60);    ///< tracking errors
  double position_amplitude_m = 0.01;
  double force_amplitude_n = 1.0;
};

/// results[i][j] at alphas[i], betas[j].
struct Sweep {
  SweepSettings settings;
  std::vector<std::vector<PointResult>> results;
  double StableFraction() const;
};
PointResult Analyse(const Plant& plant, const Estimates& e, const SweepSettings& s);
Sweep RunSweep(const SweepSettings& s);

/// Evenly spaced values lo, lo + step, ..., hi (inclusive, step > 0).
Eigen::VectorXd Range(double lo, double hi, double step);

}  // namespace rsoi::teleoperation
