#pragma once
/// @file
/// One palpation as the estimators see it: it starts at contact onset, where the palpated point
/// and the palpation axis are fixed, and ends at release. In between every tick gives the
/// indentation along the axis.
///
/// Geometry (robot frame, SI): `d` is the unit push direction (into the tissue), `p_c` the tool
/// tip at onset. Then
///
///     x    = (p - p_c) . d      depth into the tissue from the contact point (m)
///     xdot = v . d              its rate (m/s)
///     f    = -F . d             the force component resisting the push (N, > 0 when pressing)
///
/// F is the force on the tool, as tissue_phantom and force_sensor report it (the tissue pushes
/// the tool out along the surface normal), so pressing gives f > 0.
///
/// With `follow_force`, d is re-estimated every tick as minus the direction of the sum of the
/// measured forces since onset: the contact normal of a frictionless contact. A tool pushed
/// straight down on a slope whose normal is tilted by an angle a from the axis measures only
/// cos(a) of the normal force and, the tissue law being along the normal, cos(a) of the normal
/// indentation (more when the tool slides down the slope); with n = 1.5 the fixed axis reads k
/// low by cos(a)^2.5 and more: 20-40 % on the prostate phantom's hillsides. Along the normal,
/// sliding along the surface does not count as indentation. The force sum is weighted by the
/// force itself, so the noisy first samples at the contact threshold hardly tilt it.

#include <Eigen/Core>

namespace rsoi::estimation {

/// Indentation at one tick, plus what was measured at onset.
struct Indentation {
  double x = 0.0;        ///< m
  double xdot = 0.0;     ///< m/s
  double f = 0.0;        ///< N
  double f_onset = 0.0;  ///< f at the onset tick (N)
  double xdot_onset = 0.0;
};

struct AxisConfig {
  Eigen::Vector3d push_direction = -Eigen::Vector3d::UnitZ();  ///< normalised at Configure
  /// Take d = -F/|F| at onset (the direction the tissue pushes back); the fixed direction when
  /// |F| is below `min_force_n` at onset.
  bool from_force_at_contact = false;
  /// Re-estimate d every tick as -sum(F)/|sum(F)| over the palpation so far (the contact normal);
  /// d keeps its onset value while |sum(F)| < `min_force_n`.
  bool follow_force = false;
  double min_force_n = 0.01;
};

enum class SessionEvent { kNone, kOnset, kRelease };

class ContactSession {
 public:
  /// Throws std::invalid_argument on a zero direction.
  void Configure(const AxisConfig& config);
  /// Ends any palpation (no event).
  void Reset();
  /// Advances with this tick's contact flag and (finite) measurements.
  SessionEvent Update(bool contact, const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& force);
  /// Ends a palpation without a contact flag (inputs lost); kRelease if one was running.
  SessionEvent Release();

  bool in_contact() const { return in_contact_; }
  /// Valid in contact: the palpated point fixed at onset, the push direction (fixed at onset, or
  /// following the force).
  const Eigen::Vector3d& location() const { return location_; }
  const Eigen::Vector3d& direction() const { return direction_; }
  /// This tick's indentation (valid in contact).
  const Indentation& indentation() const { return sample_; }

 private:
  AxisConfig config_;
  bool in_contact_ = false;
  Eigen::Vector3d location_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_ = -Eigen::Vector3d::UnitZ();
  Eigen::Vector3d force_sum_ = Eigen::Vector3d::Zero();
  Indentation sample_;
};

}  // namespace rsoi::estimation
