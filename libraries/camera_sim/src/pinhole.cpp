#include "rsoi/camera_sim/pinhole.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rsoi::camera_sim {

Eigen::Vector3d Pinhole::RayDirection(double u, double v) const {
  const Eigen::Vector3d d_cam((u - cx) / fx, (v - cy) / fy, 1.0);
  return (pose.linear() * d_cam).normalized();
}

std::optional<Eigen::Vector3d> Pinhole::Project(const Eigen::Vector3d& p_phantom) const {
  const Eigen::Vector3d p = pose.inverse() * p_phantom;
  if (p.z() <= 0.0) return std::nullopt;
  return Eigen::Vector3d(fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy, p.z());
}

Eigen::Vector3d Pinhole::BackProject(double u, double v, double depth) const {
  const Eigen::Vector3d p_cam(depth * (u - cx) / fx, depth * (v - cy) / fy, depth);
  return pose * p_cam;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d line = target - eye;
  if (line.norm() < 1e-9) throw std::invalid_argument("the eye and the target coincide");
  const Eigen::Vector3d z = line.normalized();
  const Eigen::Vector3d right = z.cross(up);
  if (right.norm() < 1e-6 * up.norm() || up.norm() < 1e-12) {
    throw std::invalid_argument("up is zero or parallel to the line of sight");
  }
  const Eigen::Vector3d x = right.normalized();
  const Eigen::Vector3d y = z.cross(x);  // points down in the image
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

double FocalFromFov(int width, double hfov_deg) {
  return 0.5 * static_cast<double>(width) / std::tan(0.5 * hfov_deg * std::numbers::pi / 180.0);
}

Pinhole MakePinhole(int width, int height, double focal_px, const Eigen::Isometry3d& pose) {
  Pinhole cam;
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = focal_px;
  cam.cx = 0.5 * static_cast<double>(width - 1);
  cam.cy = 0.5 * static_cast<double>(height - 1);
  cam.pose = pose;
  return cam;
}

Pinhole RightOf(const Pinhole& left, double baseline_m) {
  Pinhole right = left;
  right.pose.translation() = left.pose * Eigen::Vector3d(baseline_m, 0.0, 0.0);
  return right;
}

msg::CameraInfo MakeCameraInfo(const Pinhole& left, double baseline_m) {
  msg::CameraInfo info;
  info.width = static_cast<std::uint32_t>(left.width);
  info.height = static_cast<std::uint32_t>(left.height);
  info.distortion_model = "plumb_bob";
  info.d = {0.0, 0.0, 0.0, 0.0, 0.0};
  info.k = {left.fx, 0.0, left.cx, 0.0, left.fy, left.cy, 0.0, 0.0, 1.0};
  info.p = {left.fx, 0.0, left.cx, 0.0, 0.0, left.fy, left.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  info.baseline_m = baseline_m;
  return info;
}

}  // namespace rsoi::camera_sim
