#include "rsoi/registration/registration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace rsoi::registration {

Eigen::Isometry3d LocalFrameFromThreePoints(const Eigen::Vector3d& p_o, const Eigen::Vector3d& p_x,
                                            const Eigen::Vector3d& p_y, double min_separation_m) {
  if (!p_o.allFinite() || !p_x.allFinite() || !p_y.allFinite()) {
    throw std::invalid_argument("local frame: a measured point is not finite");
  }
  const Eigen::Vector3d ox = p_x - p_o;
  if (ox.norm() < min_separation_m) {
    throw std::invalid_argument("local frame: the x-axis point is " + std::to_string(ox.norm()) +
                                " m from the origin, expected at least " + std::to_string(min_separation_m) + " m");
  }
  const Eigen::Vector3d ux = ox.normalized();
  const Eigen::Vector3d oy = p_y - p_o;
  const Eigen::Vector3d z = ux.cross(oy);
  if (z.norm() < min_separation_m) {
    throw std::invalid_argument("local frame: the y-axis point is " + std::to_string(z.norm()) +
                                " m from the x axis, expected at least " + std::to_string(min_separation_m) +
                                " m (the three points are nearly collinear)");
  }
  const Eigen::Vector3d uz = z.normalized();
  const Eigen::Vector3d uy = uz.cross(ux);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = ux;
  pose.linear().col(1) = uy;
  pose.linear().col(2) = uz;
  pose.translation() = p_o;
  return pose;
}

double LineSpread(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 2) return 0.0;
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = points[i];
  const Eigen::Vector3d mean = m.rowwise().mean();
  m.colwise() -= mean;
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(m);
  return svd.singularValues()(1) / std::sqrt(static_cast<double>(points.size()));
}

RigidFit FitRigid(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                  double min_spread_m) {
  if (source.size() != target.size()) {
    throw std::invalid_argument("rigid fit: " + std::to_string(source.size()) + " source points but " +
                                std::to_string(target.size()) + " target points");
  }
  if (source.size() < 3) {
    throw std::invalid_argument("rigid fit: expected at least 3 point pairs, got " + std::to_string(source.size()));
  }
  const auto n = static_cast<Eigen::Index>(source.size());
  Eigen::Matrix3Xd src(3, n);
  Eigen::Matrix3Xd dst(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& s = source[static_cast<std::size_t>(i)];
    const auto& t = target[static_cast<std::size_t>(i)];
    if (!s.allFinite() || !t.allFinite()) {
      throw std::invalid_argument("rigid fit: point pair " + std::to_string(i) + " is not finite");
    }
    src.col(i) = s;
    dst.col(i) = t;
  }
  const double spread = LineSpread(source);
  if (!(spread > min_spread_m)) {
    throw std::invalid_argument("rigid fit: the source points are nearly collinear (spread " + std::to_string(spread) +
                                " m, expected more than " + std::to_string(min_spread_m) + " m)");
  }
  // Arun's SVD solution with Umeyama's reflection correction; with_scaling = false.
  const Eigen::Matrix4d m = Eigen::umeyama(src, dst, false);
  RigidFit fit;
  fit.transform.matrix() = m;
  fit.count = static_cast<int>(n);
  double sum2 = 0.0;
  fit.residuals_m.reserve(source.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const double r = (dst.col(i) - fit.transform * Eigen::Vector3d(src.col(i))).norm();
    fit.residuals_m.push_back(r);
    sum2 += r * r;
    fit.max_m = std::max(fit.max_m, r);
  }
  fit.rms_m = std::sqrt(sum2 / static_cast<double>(n));
  return fit;
}

rsoi::msg::Transform ToTransform(const Eigen::Isometry3d& pose, const std::string& parent, const std::string& child) {
  rsoi::msg::Transform t;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.translation = pose.translation();
  t.rotation = Eigen::Quaterniond(pose.rotation()).normalized();
  return t;
}

Eigen::Isometry3d LocalInCamera(const Eigen::Isometry3d& camera_in_robot, const Eigen::Isometry3d& local_in_robot) {
  return camera_in_robot.inverse() * local_in_robot;
}

}  // namespace rsoi::registration
