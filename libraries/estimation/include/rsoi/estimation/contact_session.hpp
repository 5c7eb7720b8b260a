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

#include <Eigen/Core>

namespace rsoi::estimation {

/// Indentation at one tick, plus what was measured at onset.
struct Indentation {
  double x = 0.0;         ///< m
  double xdot = 0.0;      ///< m/s
  double f = 0.0;         ///< N
  double f_onset = 0.0;   ///< f at the onset tick (N)
  double xdot_onset = 0.0;
};

struct AxisConfig {
  Eigen::Vector3d push_direction = -Eigen::Vector3d::UnitZ();  ///< normalised at Configure
  /// Take d = -F/|F| at onset (the direction the tissue pushes back); the fixed direction when
  /// |F| is below `min_force_n` at onset.
  bool from_force_at_contact = false;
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
  /// Valid in contact: the palpated point and push direction fixed at onset.
  const Eigen::Vector3d& location() const { return location_; }
  const Eigen::Vector3d& direction() const { return direction_; }
  /// This tick's indentation (valid in contact).
  const Indentation& indentation() const { return sample_; }

 private:
  AxisConfig config_;
  bool in_contact_ = false;
  Eigen::Vector3d location_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_ = -Eigen::Vector3d::UnitZ();
  Indentation sample_;
};

}  // namespace rsoi::estimation
