#include "arm_model.hpp"

namespace rsoi::sim_arm {

LimitReport ArmModel::Step(const Eigen::Vector3d& f_cmd, const Eigen::Vector3d& f_ext, double dt) {
  LimitReport r;
  r.requested_force = f_cmd;
  r.applied_force = f_cmd;
  const double norm = f_cmd.norm();
  if (norm > p_.max_force_n) {
    // Saturate the magnitude, keep the direction (what a current-limited amplifier does).
    r.applied_force = f_cmd * (p_.max_force_n / norm);
    r.force_limited = true;
  }
  const Eigen::Vector3d f = r.applied_force + f_ext - p_.damping_ns_per_m * v_;
  const Eigen::Vector3d v_free = v_ + (dt / p_.mass_kg) * f;
  v_ = v_free;
  x_ += dt * v_;
  // Mechanical stops: an axis that leaves the box is put back on the wall and loses its
  // outward velocity; the impulse that took is the wall's force.
  for (int i = 0; i < 3; ++i) {
    if (x_[i] < p_.workspace_min[i]) {
      x_[i] = p_.workspace_min[i];
      v_[i] = 0.0;
      r.at_wall = true;
    } else if (x_[i] > p_.workspace_max[i]) {
      x_[i] = p_.workspace_max[i];
      v_[i] = 0.0;
      r.at_wall = true;
    } else if ((x_[i] == p_.workspace_min[i] && v_[i] < 0) || (x_[i] == p_.workspace_max[i] && v_[i] > 0)) {
      v_[i] = 0.0;
      r.at_wall = true;
    }
  }
  r.wall_force = (p_.mass_kg / dt) * (v_ - v_free);
  return r;
}

}  // namespace rsoi::sim_arm
