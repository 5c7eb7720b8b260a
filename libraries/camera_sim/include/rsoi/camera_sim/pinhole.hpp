#pragma once
/// @file
/// The pinhole camera model of the simulated stereo head: no distortion, rectified, both cameras
/// share intrinsics and orientation; the right one sits `baseline` along the left one's +x.

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <rsoi/msg/vision.hpp>

namespace rsoi::camera_sim {

/// One pinhole camera. Optical frame as in OpenCV and ROS: x right, y down, z forward. Pixel
/// (u = column, v = row) has its centre at integer coordinates, so the image centre is
/// ((width - 1) / 2, (height - 1) / 2).
struct Pinhole {
  int width = 0;
  int height = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  /// The optical frame in the phantom frame: p_phantom = pose * p_camera.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();

  Eigen::Vector3d origin() const { return pose.translation(); }
  /// Unit direction (phantom frame) of the ray through pixel (u, v).
  Eigen::Vector3d RayDirection(double u, double v) const;
  /// The optical axis (phantom frame), unit.
  Eigen::Vector3d Axis() const { return pose.linear().col(2); }
  /// (u, v, depth along the optical axis) of a phantom-frame point; nullopt behind the camera.
  std::optional<Eigen::Vector3d> Project(const Eigen::Vector3d& p_phantom) const;
  /// The phantom-frame point seen at pixel (u, v) at `depth` metres along the optical axis.
  Eigen::Vector3d BackProject(double u, double v, double depth) const;
};

/// The optical frame at `eye` looking at `target`, with `up` pointing to the top of the image.
/// Throws std::invalid_argument when eye == target or up is parallel to the line of sight.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

/// Focal length (px) giving a horizontal field of view of `hfov_deg` over `width` pixels.
double FocalFromFov(int width, double hfov_deg);

/// A centred pinhole of the given size and focal length (square pixels) at `pose`.
Pinhole MakePinhole(int width, int height, double focal_px, const Eigen::Isometry3d& pose);

/// The right camera of a rectified pair: the left one moved `baseline_m` along its own +x.
Pinhole RightOf(const Pinhole& left, double baseline_m);

/// CameraInfo of the left camera (ROS convention): K, R = I, P = [K | 0], no distortion, and
/// the baseline. The right camera's projection is the same with P[3] = -fx * baseline.
msg::CameraInfo MakeCameraInfo(const Pinhole& left, double baseline_m);

}  // namespace rsoi::camera_sim
