#pragma once
/// @file
/// Rigid registration between the robot, camera and patient-local frames (Yamamoto 2011, 4.2.4
/// and 2.4.4; SCIENCE.md §5):
/// - the three-point local frame measured with the robot tip (origin, a point on the local x axis,
///   a point in the local x-y plane on the +y side);
/// - the least-squares rigid fit of N >= 3 paired points (Arun, Huang and Blostein 1987), computed
///   with Eigen's umeyama (the SVD solution with the reflection guard, no scaling), with its
///   residual.
/// Transforms follow rsoi.msg.Transform: the pose of the child in the parent, p_parent = R p_child + t.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <rsoi/msg/geometry.hpp>

namespace rsoi::registration {

/// The local frame of §5 from three robot-frame tip positions: u_x along (p_x - p_o),
/// u_z = u_x x (p_y - p_o) normalised, u_y = u_z x u_x; R = [u_x u_y u_z], origin p_o.
/// Returns the pose of the local frame in the robot frame (p_robot = R p_local + p_o).
/// Throws std::invalid_argument when the points are (nearly) coincident or collinear:
/// `min_separation_m` bounds |p_x - p_o| and the distance of p_y from the x axis.
Eigen::Isometry3d LocalFrameFromThreePoints(const Eigen::Vector3d& p_o, const Eigen::Vector3d& p_x,
                                            const Eigen::Vector3d& p_y, double min_separation_m = 1e-3);

/// The result of a rigid fit: `transform` maps the source points onto the target points
/// (target ≈ transform * source).
struct RigidFit {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  double rms_m = 0.0;               ///< root mean square of |target_i - transform * source_i|
  double max_m = 0.0;               ///< largest of those distances
  int count = 0;                    ///< number of point pairs used
  std::vector<double> residuals_m;  ///< per pair, in input order
};

/// Least-squares rigid transform (rotation and translation, no scale) with target ≈ T source.
/// Throws std::invalid_argument when the sizes differ, fewer than 3 pairs are given, a point is
/// not finite, or the source points are (nearly) collinear: the second singular value of the
/// centred source points, per point, must exceed `min_spread_m`.
RigidFit FitRigid(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                  double min_spread_m = 1e-4);

/// The smallest spread (m, RMS distance from the best-fit line) of a point set: 0 for collinear
/// points. What FitRigid checks.
double LineSpread(const std::vector<Eigen::Vector3d>& points);

/// An rsoi.msg.Transform from an isometry: the pose of `child` in `parent`.
rsoi::msg::Transform ToTransform(const Eigen::Isometry3d& pose, const std::string& parent, const std::string& child);

/// The camera from the local frame (§5): ^C P = (^R_C T)^-1 ^R_L T ^L P, i.e. the pose of the
/// local frame in the camera frame given the camera's and the local frame's poses in the robot frame.
Eigen::Isometry3d LocalInCamera(const Eigen::Isometry3d& camera_in_robot, const Eigen::Isometry3d& local_in_robot);

}  // namespace rsoi::registration
