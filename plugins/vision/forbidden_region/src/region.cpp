#include "region.hpp"

#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace rsoi::forbidden_region {

ImagePolygon::ImagePolygon(std::vector<Eigen::Vector2d> vertices) : vertices_(std::move(vertices)) {
  if (vertices_.size() < 3) throw std::invalid_argument("a polygon needs at least 3 vertices");
  for (const auto& v : vertices_) {
    contour_.push_back(static_cast<float>(v.x()));
    contour_.push_back(static_cast<float>(v.y()));
  }
}

bool ImagePolygon::Contains(double x, double y) const {
  const cv::Mat contour(static_cast<int>(vertices_.size()), 1, CV_32FC2, const_cast<float*>(contour_.data()));
  return cv::pointPolygonTest(contour, cv::Point2f(static_cast<float>(x), static_cast<float>(y)), false) >= 0.0;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d line = target - eye;
  if (line.norm() < 1e-9) throw std::invalid_argument("the eye and the target coincide");
  const Eigen::Vector3d z = line.normalized();
  const Eigen::Vector3d right = z.cross(up);
  if (up.norm() < 1e-12 || right.norm() < 1e-6 * up.norm()) {
    throw std::invalid_argument("up is zero or parallel to the line of sight");
  }
  const Eigen::Vector3d x = right.normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

Eigen::Isometry3d CameraInRobotFromLookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                          const Eigen::Vector3d& up, const Eigen::Vector3d& phantom_origin) {
  return Eigen::Translation3d(phantom_origin) * LookAt(eye, target, up);
}

}  // namespace rsoi::forbidden_region
