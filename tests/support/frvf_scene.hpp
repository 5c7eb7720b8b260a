#pragma once
/// @file
/// The virtual-fixture test scene: the simulated camera (rsoi_camera_sim, stereo_camera_sim's model)
/// and forbidden polygons drawn in its left image from robot-frame rectangles, as a person would
/// draw them with the mouse. Header-only; link rsoi_camera_sim.

#include <algorithm>
#include <vector>

#include <nlohmann/json.hpp>

#include "rsoi/camera_sim/pinhole.hpp"
#include "rsoi/phantom/phantom.hpp"

namespace rsoi::testing {

struct FrvfScene {
  int width = 320;
  int height = 192;
  double hfov_deg = 66.0;
  Eigen::Vector3d eye{0.07, -0.34, 0.5};  // stereo_camera_sim's defaults (phantom frame)
  Eigen::Vector3d target{0.07, 0.06, 0.015};
  Eigen::Vector3d up{0.0, 0.0, 1.0};
  Eigen::Vector3d origin{-0.07, -0.06, -0.04};  // phantom frame origin in the robot frame

  camera_sim::Pinhole Left() const {
    return camera_sim::MakePinhole(width, height, camera_sim::FocalFromFov(width, hfov_deg),
                                   camera_sim::LookAt(eye, target, up));
  }
  /// The camera config for stereo_camera_sim.
  nlohmann::json CameraConfig() const {
    return {{"width", width},
            {"height", height},
            {"horizontal_fov_deg", hfov_deg},
            {"eye", {eye.x(), eye.y(), eye.z()}},
            {"target", {target.x(), target.y(), target.z()}},
            {"up", {up.x(), up.y(), up.z()}},
            {"phantom_origin_m", {origin.x(), origin.y(), origin.z()}}};
  }
  /// forbidden_region's camera_pose in the look-at form.
  nlohmann::json CameraPose() const {
    return {{"eye", {eye.x(), eye.y(), eye.z()}},
            {"target", {target.x(), target.y(), target.z()}},
            {"up", {up.x(), up.y(), up.z()}},
            {"phantom_origin_m", {origin.x(), origin.y(), origin.z()}}};
  }
  /// Pixel polygon of a robot-frame rectangle [x0, x1] x [y0, y1] on the phantom's surface,
  /// `per_side` vertices per side.
  nlohmann::json Polygon(const phantom::Phantom& p, double x0, double x1, double y0, double y1,
                         int per_side = 4) const {
    const auto cam = Left();
    nlohmann::json poly = nlohmann::json::array();
    const auto add = [&](double x, double y) {
      const Eigen::Vector3d local(x - origin.x(), y - origin.y(), 0.0);
      const auto uvz = cam.Project(Eigen::Vector3d(local.x(), local.y(), p.Height(local.x(), local.y())));
      poly.push_back({(*uvz).x(), (*uvz).y()});
    };
    for (int i = 0; i < per_side; ++i) add(x0 + (x1 - x0) * i / per_side, y0);
    for (int i = 0; i < per_side; ++i) add(x1, y0 + (y1 - y0) * i / per_side);
    for (int i = 0; i < per_side; ++i) add(x1 - (x1 - x0) * i / per_side, y1);
    for (int i = 0; i < per_side; ++i) add(x0, y1 - (y1 - y0) * i / per_side);
    return poly;
  }
  /// A quadrilateral ROI: the polygon's bounding box grown by `margin` pixels, clipped to the image.
  nlohmann::json Roi(const nlohmann::json& polygon, double margin = 8.0) const {
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
    for (const auto& v : polygon) {
      u0 = std::min(u0, v[0].get<double>());
      u1 = std::max(u1, v[0].get<double>());
      v0 = std::min(v0, v[1].get<double>());
      v1 = std::max(v1, v[1].get<double>());
    }
    u0 = std::max(0.0, u0 - margin);
    v0 = std::max(0.0, v0 - margin);
    u1 = std::min(width - 1.0, u1 + margin);
    v1 = std::min(height - 1.0, v1 + margin);
    return {{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}};
  }
};

}  // namespace rsoi::testing
