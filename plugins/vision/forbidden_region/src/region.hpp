#pragma once
/// @file
/// The geometry of forbidden_region: image polygons and the camera pose in the robot frame.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rsoi::forbidden_region {

/// A closed polygon in pixels (x = column, y = row); OpenCV's pointPolygonTest decides.
class ImagePolygon {
 public:
  explicit ImagePolygon(std::vector<Eigen::Vector2d> vertices);
  /// Inside or on the boundary.
  bool Contains(double x, double y) const;
  const std::vector<Eigen::Vector2d>& vertices() const { return vertices_; }

 private:
  std::vector<Eigen::Vector2d> vertices_;
  std::vector<float> contour_;  // x0 y0 x1 y1 ... for cv::Mat
};

/// The optical frame (x right, y down, z forward) at `eye` looking at `target` with `up` toward
/// the top of the image: p_parent = LookAt * p_camera. The same construction as
/// stereo_camera_sim's, so its eye/target/up reproduce the simulated camera's pose. Throws
/// std::invalid_argument for eye == target or up parallel to the line of sight.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

/// The camera pose in the robot frame from stereo_camera_sim's config: the phantom frame is the
/// robot frame translated by phantom_origin_m (axes parallel), so T_robot_camera =
/// Translation(phantom_origin) * LookAt(eye, target, up).
Eigen::Isometry3d CameraInRobotFromLookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                          const Eigen::Vector3d& up, const Eigen::Vector3d& phantom_origin);

}  // namespace rsoi::forbidden_region
