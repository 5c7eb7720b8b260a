#pragma once
/// @file
/// Hunt-Crossley f = a0 + k x^n + lambda x^n xdot estimated online by two coupled RLS estimators
/// (Diolaiti et al. 2005, with the offset a0 of Yamamoto 2011, 2.5.1):
///
///     Gamma1: theta1 = [a0, k, lambda], phi1 = [1, x^n, x^n xdot], y1 = f          (n from Gamma2)
///     Gamma2: theta2 = n,               phi2 = log x,              y2 = log((f - a0) / (k + lambda xdot))
///
/// Each uses the other's latest estimate. The estimators run in a working length unit (default
/// the dissertation's cm, where P0 = 100 I is well scaled); parameters are converted to SI at the
/// boundary: k_SI = k_w u^-n, lambda_SI = lambda_w u^-(n+1) (u = working unit in m).
///
/// Contact offset: the contact detector fires only once the force has risen above its threshold,
/// so the tool is already x0 into the tissue at "contact". With `compensate_contact_offset` the
/// indentation used is x + x0. x0 comes from the first `offset_samples` samples of the palpation:
/// with the initial n and the initial ratio r = lambda / k (the tissue's damping time scale, the
/// same for soft tissue and lump in the phantom), g = ((f - a0) / (1 + r xdot))^(1/n) = k^(1/n)
/// (x + x0) is linear in x, so a straight-line fit g = c (x + x0) gives x0 = intercept / slope
/// without knowing k, even while the tool decelerates after the impact. Until the window is full, x0 is the mean of
/// the depths the samples imply with the current estimates, ((f - a0)/(k + lambda xdot))^(1/n) - x;
/// if the fit fails (slope <= 0 or x0 < 0) that mean is kept. x0 is then held for the palpation.
/// (The onset sample alone is biased: the contact rule fires preferentially on a positive noise
/// excursion.)
///
/// Gamma1's covariance is bounded to trace(P0): while the tool is held still the lambda direction
/// is not excited, and forgetting would otherwise wind P up until noise throws k about.
///
/// Warm start (`warm_start`): the x0 fit's slope also gives the effective stiffness over its
/// window, from which Gamma1 restarts (near the truth, whatever the initial k), see the setting.
///
/// A tissue that changes along the tool's path (a tool sliding over a lump's rim while it
/// indents) is absorbed by a free a0 and by Gamma2's n; `hold_a0`, `session_n` and
/// `hold_on_unloading` (all off here, on in rls_hunt_crossley) fit k, lambda at a fixed a0 and at
/// the session's n, and stop at the start of the unloading. See the settings.
///
/// Guards: x + x0 <= 0 skips both updates (nothing indented); Gamma2 is skipped while
/// x + x0 <= `min_log_depth` or (f - a0) / (k + lambda xdot) <= 0; n is clamped to `n_range`.
/// Each skip is counted.

#include <array>
#include <cstdint>

#include "rsoi/estimation/contact_session.hpp"
#include "rsoi/estimation/estimator_component.hpp"
#include "rsoi/estimation/rls.hpp"

namespace rsoi::estimation {

struct HuntCrossleySettings {
  double a0 = 0.0;          ///< N
  double k = 5000.0;        ///< N/m^n (SI)
  double lambda = 50000.0;  ///< N s/m^(n+1) (SI)
  double n = 1.5;
  double beta1 = 0.98;
  double beta2 = 0.98;
  Eigen::Vector3d p0_1 =
      Eigen::Vector3d::Constant(100.0);  ///< diagonal of P0 of Gamma1 [a0, k, lambda] (working units)
  double p0_2 = 100.0;                   ///< P0 of Gamma2
  double unit_m = 0.01;
  /// Gamma2 waits until the indentation exceeds this: over a shallow, narrow range of log x a
  /// wrong initial k is absorbed into n (the pair then never recovers, see the tests); until then
  /// n stays at its initial value and Gamma1 alone fits a0, k, lambda.
  double min_log_depth_m = 0.002;
  double n_min = 0.5;
  double n_max = 3.0;
  bool compensate_contact_offset = true;
  int offset_samples = 50;
  /// Warm start (needs compensate_contact_offset): when the x0 fit completes, its slope c gives
  /// k = c^n; Gamma1 restarts from that k, lambda = r k (r = the initial lambda / k) and P0.
  /// Off here (the library keeps the dissertation's method); rls_hunt_crossley turns it on by default.
  bool warm_start = false;
  /// a0 stays at its initial value (a known sensor offset; the contact offset is x0's): Gamma1
  /// fits k and lambda only. Free, a0 absorbs the change of the tissue along the tool's path (the
  /// tool slides over a blend rim while indenting: f = k(p) x^n with k falling as x grows reads as
  /// a0 > 0 and a lower k, and K = k x_c^n leaves a0 out). Off here (the dissertation fits a0).
  bool hold_a0 = false;
  /// Session n: k, lambda and K are fitted at the session's n, the median of the n that the
  /// coupled pair (Gamma1, Gamma2, run as ever) ended the previous palpations with (the last
  /// kSessionCapacity of them that updated n at least kSessionMinUpdates times; the initial n
  /// until one has). Within one palpation the pair also absorbs the change of the tissue along
  /// the tool's path into n (over a lump's rim n read 1.51-1.52 for 1.50, k 8 % high); the exponent
  /// is taken as the organ's, not the palpation's. Off here: the dissertation's n per palpation.
  bool session_n = false;
  /// Hold every estimate once the indentation (x + x0) falls below this fraction of its deepest
  /// value in the palpation, provided that was deeper than min_log_depth_m: what the unloading
  /// adds is shallow and, on a slope, measured where the tool slides back to. 0: never (the
  /// dissertation updates until release).
  double hold_on_unloading = 0.0;
};

class HuntCrossleyRls {
 public:
  static constexpr int kParameters = 5;  ///< a0, k, lambda, n, x0
  static constexpr int kSessionCapacity = 64;
  static constexpr int kSessionMinUpdates = 50;
  struct Skips {
    std::uint64_t not_indented = 0;  ///< both estimators skipped
    std::uint64_t log_guard = 0;     ///< Gamma2 skipped
    std::uint64_t n_clamped = 0;
    std::uint64_t warm_starts = 0;
    std::uint64_t unloading_holds = 0;  ///< palpations whose estimate was held while unloading
  };

  /// Throws std::invalid_argument naming the bad setting.
  void Configure(const HuntCrossleySettings& s);
  /// Ends a palpation (and starts the next): with session_n, the palpation's n joins the session.
  void Reset();
  ModelUpdate Update(const Indentation& s);
  /// a0 (N), k (N/m^n), lambda (N s/m^(n+1)), n, x0 (m).
  void Parameters(double* si) const;
  double Stiffness() const;
  double StiffnessIndex(double x_c) const;
  const Skips& skips() const { return skips_; }
  /// The n k and K are fitted at: the session's (session_n) or the palpation's.
  double n() const;
  /// Palpations in the session's median.
  int session_size() const { return session_count_; }
  void ClearSkips() { skips_ = {}; }

 private:
  void UpdateOffset(const Indentation& s);  // x0 in working units
  void EndPalpation();
  ModelUpdate Fit(const Indentation& s, double x, const Eigen::Vector3d& published_before, double n_published,
                  const Eigen::Vector3d& theta1_before, double n_before);
  // The estimator whose a0, k, lambda are published: Gamma1, or with session_n the fit at it.
  const Rls<3>& published() const { return s_.session_n ? at_session_n_ : gamma1_; }

  HuntCrossleySettings s_;
  Rls<3> gamma1_;
  Rls<1> gamma2_;
  Rls<3> at_session_n_;  // a0, k, lambda at session_n_ (session_n)
  double session_n_ = 1.5;
  std::array<double, kSessionCapacity> session_{};
  int session_count_ = 0;
  int session_next_ = 0;
  int gamma2_updates_ = 0;  // this palpation's
  double deepest_ = 0.0;    // this palpation's deepest x + x0, working units
  bool held_ = false;
  double x0_ = 0.0;  // working units
  double offset_sum_ = 0.0;
  int offset_count_ = 0;
  Eigen::Vector4d fit_ = Eigen::Vector4d::Zero();  // sums of x, g, x g, x^2 for the x0 fit
  double damping_ratio_ = 0.0;                     // initial lambda / k (working units, s per unit)
  Skips skips_;
};

}  // namespace rsoi::estimation
