#pragma once
/// @file
/// Controllers I and II as they run at 1 kHz (the plugins call TeleopLaw every tick), and the
/// check of the discrete loop against the continuous analysis.
///
/// Discretisation. Every block of both controllers is static in the measured positions,
/// velocities and force except the accelerations that Zhat_m = alpha (M_m s^2 + b_m s) and
/// Zhat_s = beta (M_s s^2 + b_s s) need. Those come from the measured velocity through the
/// filtered differentiator s / (tau s + 1), discretised by Tustin's rule (bilinear, s ->
/// (2/T)(z-1)/(z+1)), which keeps the filter stable for any tau > 0 and maps its pole to
/// z = (2 tau - T)/(2 tau + T). The arms themselves are sim_arm's semi-implicit Euler at T.

#include <Eigen/Core>

#include "rsoi/teleoperation/four_channel.hpp"

namespace rsoi::teleoperation {

/// y = s / (tau s + 1) u, by Tustin: y_k = c1 y_{k-1} + c2 (u_k - u_{k-1}).
class FilteredDerivative {
 public:
  void Configure(double period_s, double tau_s);
  /// Restarts at rest: output 0, previous input u.
  void Reset(const Eigen::Vector3d& u);
  Eigen::Vector3d Step(const Eigen::Vector3d& u);
  /// Internal state, for the loop check.
  void SetState(const Eigen::Vector3d& y, const Eigen::Vector3d& previous_u) {
    y_ = y;
    u_ = previous_u;
  }
  const Eigen::Vector3d& output() const { return y_; }
  const Eigen::Vector3d& previous_input() const { return u_; }

 private:
  double c1_ = 0.0;
  double c2_ = 0.0;
  Eigen::Vector3d y_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d u_ = Eigen::Vector3d::Zero();
};

/// The per-tick law's parameters: the plant's nominal masses and damping (the estimates are
/// alpha, beta times these), the PDs, gamma and the acceleration filter.
struct LawSettings {
  ControllerKind kind = ControllerKind::kII;
  Plant plant;  ///< masses, damping and PD gains; its environment fields are not used
  double alpha = 1.0;
  double beta = 1.0;
  double gamma = 0.0;
  bool master_pd = true;  ///< Controller I only
  double acceleration_filter_s = 0.002;
  /// Controller II only: the master damping C'_m of MasterDamping, -floor v_m on every axis and
  /// -2 zeta sqrt(alpha M_m Khat_e) (v_m.d) d along the push axis, Khat_e this tick's rendered
  /// stiffness. It pays for the negative damping that a causal acceleration estimate (filter lag
  /// plus the sample of delay) adds to the master-inertia cancellation alpha M_m a_m on the
  /// rendered spring: without it the 1 kHz loop is unstable with the operator off the master
  /// where the continuous analysis of 3.37 is stable.
  MasterDamping master_damping;
};

struct LawInput {
  Eigen::Vector3d master_position = Eigen::Vector3d::Zero();  ///< relative to the master origin (m)
  Eigen::Vector3d master_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d slave_position = Eigen::Vector3d::Zero();  ///< relative to the slave origin (m)
  Eigen::Vector3d slave_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d tool_force = Eigen::Vector3d::Zero();  ///< force on the slave tool (N), = -F_e
  double env_stiffness_n_per_m = 0.0;                    ///< Zhat_e = b s + k along `axis` (Controller II)
  double env_damping_ns_per_m = 0.0;
  Eigen::Vector3d axis = Eigen::Vector3d(0.0, 0.0, -1.0);  ///< unit push direction into the tissue
};

struct LawOutput {
  Eigen::Vector3d slave_force = Eigen::Vector3d::Zero();     ///< slave servo_cf (N)
  Eigen::Vector3d master_force = Eigen::Vector3d::Zero();    ///< master servo_cf (N)
  Eigen::Vector3d tracking_error = Eigen::Vector3d::Zero();  ///< master minus slave position (m)
};

/// Controllers I and II in the arms' force inputs (servo_cf), SI, three axes:
///   slave  = beta Z_s(a_m, v_m) + C_s(x_m - x_s) - (1 - gamma) f_tool
///   master = I:  alpha Z_m(a_s, v_s) + C_m(x_s - x_m) + f_tool
///            II: alpha Z_m(a_m, v_m) + Zhat_e((x_s - x_m).d) d + f_tool - b_0 v_m - b_k (v_m.d) d
/// Does not allocate.
class TeleopLaw {
 public:
  void Configure(const LawSettings& s, double period_s);
  /// Restarts the acceleration filters at rest at the current velocities.
  void Reset(const LawInput& in);
  LawOutput Step(const LawInput& in);
  FilteredDerivative& master_acceleration() { return master_accel_; }
  FilteredDerivative& slave_acceleration() { return slave_accel_; }
  const LawSettings& settings() const { return s_; }

 private:
  LawSettings s_;
  FilteredDerivative master_accel_;
  FilteredDerivative slave_accel_;
};

/// The discrete closed loop of the check, one axis: TeleopLaw at period T driving two sim_arm
/// point masses (semi-implicit Euler), the slave against Z_e = b_e s + k_e, the master free
/// (operator off) or held by the hand Z_h, and Zhat_e = delta Z_e. The controller samples the
/// arms' state at the start of a tick and its forces act during that tick. Linear, so its
/// transition matrix is built column by column from unit states; the eigenvalues are returned.
Eigen::VectorXcd DiscreteLoopPoles(const LawSettings& law, const Plant& plant, double delta, double period_s,
                                   bool with_hand = false);
/// Largest |z| of DiscreteLoopPoles: the discrete loop is stable when it is below 1.
double SpectralRadius(const Eigen::VectorXcd& poles);

}  // namespace rsoi::teleoperation
