#include "rsoi/teleoperation/discrete.hpp"

#include <Eigen/Eigenvalues>

namespace rsoi::teleoperation {

void FilteredDerivative::Configure(double period_s, double tau_s) {
  c1_ = (2.0 * tau_s - period_s) / (2.0 * tau_s + period_s);
  c2_ = 2.0 / (2.0 * tau_s + period_s);
}

void FilteredDerivative::Reset(const Eigen::Vector3d& u) {
  y_.setZero();
  u_ = u;
}

Eigen::Vector3d FilteredDerivative::Step(const Eigen::Vector3d& u) {
  y_ = c1_ * y_ + c2_ * (u - u_);
  u_ = u;
  return y_;
}

void TeleopLaw::Configure(const LawSettings& s, double period_s) {
  s_ = s;
  master_accel_.Configure(period_s, s.acceleration_filter_s);
  slave_accel_.Configure(period_s, s.acceleration_filter_s);
}

void TeleopLaw::Reset(const LawInput& in) {
  master_accel_.Reset(in.master_velocity);
  slave_accel_.Reset(in.slave_velocity);
}

LawOutput TeleopLaw::Step(const LawInput& in) {
  const Plant& p = s_.plant;
  const Eigen::Vector3d am = master_accel_.Step(in.master_velocity);
  const Eigen::Vector3d as = slave_accel_.Step(in.slave_velocity);
  const Eigen::Vector3d e = in.master_position - in.slave_position;
  const Eigen::Vector3d e_dot = in.master_velocity - in.slave_velocity;
  LawOutput out;
  out.tracking_error = e;
  // C1 X_m - C_s X_s = Zhat_s X_m + C_s (X_m - X_s); -C5 F_e = (1 - gamma) F_e with F_e = -f_tool.
  out.slave_force = s_.beta * (p.slave_mass_kg * am + p.slave_damping_ns_per_m * in.master_velocity) +
                    p.slave_kp_n_per_m * e + p.slave_kd_ns_per_m * e_dot - (1.0 - s_.gamma) * in.tool_force;
  if (s_.kind == ControllerKind::kI) {
    // -C_m X_m - C4 X_s = Zhat_m X_s + C_m (X_s - X_m); -C2 F_e = f_tool.
    out.master_force =
        s_.alpha * (p.master_mass_kg * as + p.master_damping_ns_per_m * in.slave_velocity) + in.tool_force;
    if (s_.master_pd) out.master_force -= p.master_kp_n_per_m * e + p.master_kd_ns_per_m * e_dot;
  } else {
    // C_m = Zhat_e - Zhat_m, C4 = -Zhat_e: Zhat_m X_m + Zhat_e (X_s - X_m) + f_tool.
    const double along = -(in.env_stiffness_n_per_m * e.dot(in.axis) + in.env_damping_ns_per_m * e_dot.dot(in.axis));
    // C'_m: the floor on every axis, the stiffness-sized part along the axis (one sqrt a tick).
    const double floor = s_.master_damping.floor_ns_per_m;
    const double b_axis = s_.master_damping.AlongAxis(s_.alpha, p.master_mass_kg, in.env_stiffness_n_per_m) - floor;
    out.master_force = s_.alpha * (p.master_mass_kg * am + p.master_damping_ns_per_m * in.master_velocity) +
                       (along - b_axis * in.master_velocity.dot(in.axis)) * in.axis + in.tool_force -
                       floor * in.master_velocity;
  }
  return out;
}

namespace {
// One-axis loop state: x_m, v_m, x_s, v_s, then the two filters' (output, previous input).
constexpr int kStates = 8;
using State = Eigen::Matrix<double, kStates, 1>;

State Advance(TeleopLaw& law, const Plant& plant, double delta, double period_s, bool with_hand, const State& x) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  law.master_acceleration().SetState(x[4] * z, x[5] * z);
  law.slave_acceleration().SetState(x[6] * z, x[7] * z);
  // The axis is +z and x_s is the indentation: the tissue pushes back along -z.
  LawInput in;
  in.axis = z;
  in.master_position = x[0] * z;
  in.master_velocity = x[1] * z;
  in.slave_position = x[2] * z;
  in.slave_velocity = x[3] * z;
  in.tool_force = -(plant.env_stiffness_n_per_m * x[2] + plant.env_damping_ns_per_m * x[3]) * z;
  in.env_stiffness_n_per_m = delta * plant.env_stiffness_n_per_m;
  in.env_damping_ns_per_m = delta * plant.env_damping_ns_per_m;
  const LawOutput out = law.Step(in);
  const double hand = with_hand ? -(plant.hand_stiffness_n_per_m * x[0] + plant.hand_damping_ns_per_m * x[1]) : 0.0;
  State next;
  // sim_arm: v += T/m (f_cmd + f_ext - b v), then x += T v.
  next[1] =
      x[1] + period_s / plant.master_mass_kg * (out.master_force.z() + hand - plant.master_damping_ns_per_m * x[1]);
  next[0] = x[0] + period_s * next[1];
  next[3] = x[3] + period_s / plant.slave_mass_kg *
                       (out.slave_force.z() + in.tool_force.z() - plant.slave_damping_ns_per_m * x[3]);
  next[2] = x[2] + period_s * next[3];
  next[4] = law.master_acceleration().output().z();
  next[5] = law.master_acceleration().previous_input().z();
  next[6] = law.slave_acceleration().output().z();
  next[7] = law.slave_acceleration().previous_input().z();
  return next;
}
}  // namespace

Eigen::VectorXcd DiscreteLoopPoles(const LawSettings& settings, const Plant& plant, double delta, double period_s,
                                   bool with_hand) {
  TeleopLaw law;
  law.Configure(settings, period_s);
  Eigen::Matrix<double, kStates, kStates> a;
  for (int j = 0; j < kStates; ++j) a.col(j) = Advance(law, plant, delta, period_s, with_hand, State::Unit(j));
  return Eigen::EigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(a), false).eigenvalues();
}

double SpectralRadius(const Eigen::VectorXcd& poles) { return poles.size() == 0 ? 0.0 : poles.cwiseAbs().maxCoeff(); }

}  // namespace rsoi::teleoperation
