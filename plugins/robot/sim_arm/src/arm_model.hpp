#pragma once
/// @file
/// The point-mass model of a 3-DOF impedance-type haptic device (PHANToM-like), independent of
/// ports: m a = f_cmd + f_ext - b v, semi-implicit Euler, a force limit on f_cmd and mechanical
/// stops at a workspace box. Neither limit is applied silently: Step() says what each one did.

#include <Eigen/Core>

namespace rsoi::sim_arm {

struct ArmParameters {
  double mass_kg = 0.136;
  double damping_ns_per_m = 0.5;
  double max_force_n = 8.5;
  Eigen::Vector3d workspace_min{-0.1905, -0.1335, -0.0955};
  Eigen::Vector3d workspace_max{0.1905, 0.1335, 0.0955};
};

/// What the limits did in one step.
struct LimitReport {
  Eigen::Vector3d requested_force = Eigen::Vector3d::Zero();  ///< f_cmd before the force limit (N)
  Eigen::Vector3d applied_force = Eigen::Vector3d::Zero();    ///< f_cmd after it (N)
  Eigen::Vector3d wall_force = Eigen::Vector3d::Zero();       ///< force the workspace stops exerted (N)
  bool force_limited = false;
  bool at_wall = false;
};

class ArmModel {
 public:
  explicit ArmModel(const ArmParameters& p = {}) : p_(p) {}
  const ArmParameters& parameters() const { return p_; }

  void Reset(const Eigen::Vector3d& position) {
    x_ = position;
    v_.setZero();
  }
  /// The device is braked: it keeps its position, its velocity is zero, it applies no force.
  void Hold() { v_.setZero(); }
  /// One step of dt seconds under command force f_cmd and external force f_ext.
  LimitReport Step(const Eigen::Vector3d& f_cmd, const Eigen::Vector3d& f_ext, double dt);

  bool Inside(const Eigen::Vector3d& x) const {
    return (x.array() >= p_.workspace_min.array()).all() && (x.array() <= p_.workspace_max.array()).all();
  }
  const Eigen::Vector3d& position() const { return x_; }
  const Eigen::Vector3d& velocity() const { return v_; }

 private:
  ArmParameters p_;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
};

}  // namespace rsoi::sim_arm
