#pragma once
// Distinctive values of every standard message and an exact comparison, for round-trip tests.
#include <gtest/gtest.h>

#include <numeric>

#include "rsoi/msg/all.hpp"

namespace rsoi::framework::dds::testing {

inline msg::Header Head(std::uint64_t seq) { return {1'234'567'890'123 + static_cast<TimeNs>(seq), "frame_" + std::to_string(seq), seq}; }

template <class T>
T Sample();

template <>
inline msg::Vector3 Sample() { return {Head(1), {1.5, -2.25, 3e-9}}; }
template <>
inline msg::Pose Sample() {
  return {Head(2), {0.1, 0.2, -0.3}, Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()))};
}
template <>
inline msg::Twist Sample() { return {Head(3), {1, 2, 3}, {-4, -5, -6}}; }
template <>
inline msg::Wrench Sample() { return {Head(4), {0.5, -1.5, 2.5}, {1e-3, -2e-3, 3e-3}}; }
template <>
inline msg::Transform Sample() {
  return {Head(5), "tool_tip", {0.01, 0.02, 0.03}, Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5)};
}
template <>
inline msg::JointState Sample() { return {Head(6), {"j1", "j2", "j3"}, {0.1, 0.2, 0.3}, {1, 2, 3}, {-1, -2, -3}}; }
template <>
inline msg::OperatingState Sample() { return {Head(7), msg::OperatingState::State::kPaused, true, true}; }
template <>
inline msg::StateCommand Sample() { return {Head(8), msg::StateCommand::Command::kResume}; }
template <>
inline msg::ContactEvent Sample() { return {Head(9), true, {0.01, -0.02, 0.05}, 1.75}; }
template <>
inline msg::TissueEstimate Sample() {
  return {Head(10), "hunt_crossley", {"k", "b", "n", "a0"}, {120.0, 3.5, 1.4, -0.2}, 120.0, 0.85, true, 0.012,
          true, {0.03, 0.04, 0.0}};
}
inline msg::Image MakeImage(std::uint32_t w, std::uint32_t h, std::uint8_t seed) {
  msg::Image im;
  im.header = Head(11);
  im.width = w;
  im.height = h;
  im.stride = 3 * w;
  im.encoding = "rgb8";
  std::vector<std::uint8_t> px(static_cast<std::size_t>(im.stride) * h);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>((i * 31 + seed) % 251);
  im.data = std::make_shared<const std::vector<std::uint8_t>>(std::move(px));
  return im;
}
template <>
inline msg::Image Sample() { return MakeImage(64, 48, 7); }
template <>
inline msg::StereoImage Sample() { return {Head(12), MakeImage(32, 24, 1), MakeImage(32, 24, 2)}; }
template <>
inline msg::CameraInfo Sample() {
  msg::CameraInfo c;
  c.header = Head(13);
  c.width = 1280;
  c.height = 768;
  c.d = {0.1, -0.01, 0.001, 0.0, 0.0};
  std::iota(c.k.begin(), c.k.end(), 1.0);
  std::iota(c.p.begin(), c.p.end(), 10.0);
  c.r[1] = 0.01;
  c.baseline_m = 0.0054;
  return c;
}
inline msg::PointCloud MakeCloud(std::size_t n, bool extras) {
  auto d = std::make_shared<msg::PointCloudData>();
  for (std::size_t i = 0; i < n; ++i) {
    const float f = static_cast<float>(i);
    d->xyz.emplace_back(f * 1e-4f, -f * 2e-4f, 0.1f + f * 1e-6f);
    if (extras) {
      d->normals.emplace_back(0.f, 0.f, 1.f);
      d->rgb.push_back({static_cast<std::uint8_t>(i % 256), static_cast<std::uint8_t>(i / 256 % 256), 9});
      d->row.push_back(static_cast<std::int32_t>(i / 1280));
      d->col.push_back(static_cast<std::int32_t>(i % 1280));
    }
  }
  msg::PointCloud c;
  c.header = Head(14);
  c.data = std::move(d);
  return c;
}
template <>
inline msg::PointCloud Sample() { return MakeCloud(1000, true); }
template <>
inline msg::Polygon2D Sample() { return {Head(15), {{1, 2}, {3, 4}, {5, -6}}}; }
template <>
inline msg::ModeCommand Sample() { return {Head(16), "palpation", 42}; }
template <>
inline msg::ModeAck Sample() {
  return {Head(17), 42, "palpation", "teleoperation", true, "ok", {"estimator", "overlay"}, {"fixture"}};
}

// --- exact comparison ---------------------------------------------------------------------
inline ::testing::AssertionResult Same(const msg::Image& a, const msg::Image& b) {
  if (!(a.header == b.header) || a.width != b.width || a.height != b.height || a.stride != b.stride ||
      a.encoding != b.encoding) {
    return ::testing::AssertionFailure() << "image fields differ";
  }
  const std::size_t na = a.data ? a.data->size() : 0;
  const std::size_t nb = b.data ? b.data->size() : 0;
  if (na != nb) return ::testing::AssertionFailure() << "pixel bytes " << na << " vs " << nb;
  if (na > 0 && *a.data != *b.data) return ::testing::AssertionFailure() << "pixels differ";
  return ::testing::AssertionSuccess();
}
inline ::testing::AssertionResult Same(const msg::PointCloud& a, const msg::PointCloud& b) {
  static const msg::PointCloudData kEmpty;
  const auto& da = a.data ? *a.data : kEmpty;
  const auto& db = b.data ? *b.data : kEmpty;
  if (!(a.header == b.header)) return ::testing::AssertionFailure() << "headers differ";
  if (da.xyz != db.xyz || da.normals != db.normals || da.rgb != db.rgb || da.row != db.row || da.col != db.col) {
    return ::testing::AssertionFailure() << "points differ (" << da.size() << " vs " << db.size() << ")";
  }
  return ::testing::AssertionSuccess();
}
inline ::testing::AssertionResult Same(const msg::StereoImage& a, const msg::StereoImage& b) {
  if (!(a.header == b.header)) return ::testing::AssertionFailure() << "headers differ";
  auto l = Same(a.left, b.left);
  if (!l) return l << " (left)";
  auto r = Same(a.right, b.right);
  if (!r) return r << " (right)";
  return ::testing::AssertionSuccess();
}
inline bool Eq(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.coeffs() == b.coeffs(); }
#define RSOI_SAME(cond) ((cond) ? ::testing::AssertionSuccess() : ::testing::AssertionFailure() << #cond)
inline ::testing::AssertionResult Same(const msg::Vector3& a, const msg::Vector3& b) {
  return RSOI_SAME(a.header == b.header && a.value == b.value);
}
inline ::testing::AssertionResult Same(const msg::Pose& a, const msg::Pose& b) {
  return RSOI_SAME(a.header == b.header && a.position == b.position && Eq(a.orientation, b.orientation));
}
inline ::testing::AssertionResult Same(const msg::Twist& a, const msg::Twist& b) {
  return RSOI_SAME(a.header == b.header && a.linear == b.linear && a.angular == b.angular);
}
inline ::testing::AssertionResult Same(const msg::Wrench& a, const msg::Wrench& b) {
  return RSOI_SAME(a.header == b.header && a.force == b.force && a.torque == b.torque);
}
inline ::testing::AssertionResult Same(const msg::Transform& a, const msg::Transform& b) {
  return RSOI_SAME(a.header == b.header && a.child_frame_id == b.child_frame_id && a.translation == b.translation &&
                   Eq(a.rotation, b.rotation));
}
inline ::testing::AssertionResult Same(const msg::JointState& a, const msg::JointState& b) {
  return RSOI_SAME(a.header == b.header && a.name == b.name && a.position == b.position && a.velocity == b.velocity &&
                   a.effort == b.effort);
}
inline ::testing::AssertionResult Same(const msg::OperatingState& a, const msg::OperatingState& b) {
  return RSOI_SAME(a.header == b.header && a.state == b.state && a.is_homed == b.is_homed && a.is_busy == b.is_busy);
}
inline ::testing::AssertionResult Same(const msg::StateCommand& a, const msg::StateCommand& b) {
  return RSOI_SAME(a.header == b.header && a.command == b.command);
}
inline ::testing::AssertionResult Same(const msg::ContactEvent& a, const msg::ContactEvent& b) {
  return RSOI_SAME(a.header == b.header && a.in_contact == b.in_contact && a.location == b.location &&
                   a.normal_force == b.normal_force);
}
inline ::testing::AssertionResult Same(const msg::TissueEstimate& a, const msg::TissueEstimate& b) {
  return RSOI_SAME(a.header == b.header && a.model == b.model && a.parameter_names == b.parameter_names &&
                   a.parameters == b.parameters && a.stiffness == b.stiffness && a.stiffness_index == b.stiffness_index &&
                   a.converged == b.converged && a.residual == b.residual && a.in_contact == b.in_contact &&
                   a.contact_location == b.contact_location);
}
inline ::testing::AssertionResult Same(const msg::CameraInfo& a, const msg::CameraInfo& b) {
  return RSOI_SAME(a.header == b.header && a.width == b.width && a.height == b.height &&
                   a.distortion_model == b.distortion_model && a.d == b.d && a.k == b.k && a.r == b.r && a.p == b.p &&
                   a.baseline_m == b.baseline_m);
}
inline ::testing::AssertionResult Same(const msg::Polygon2D& a, const msg::Polygon2D& b) {
  return RSOI_SAME(a.header == b.header && a.points == b.points);
}
inline ::testing::AssertionResult Same(const msg::ModeCommand& a, const msg::ModeCommand& b) {
  return RSOI_SAME(a.header == b.header && a.mode == b.mode && a.request_id == b.request_id);
}
inline ::testing::AssertionResult Same(const msg::ModeAck& a, const msg::ModeAck& b) {
  return RSOI_SAME(a.header == b.header && a.request_id == b.request_id && a.mode == b.mode &&
                   a.previous_mode == b.previous_mode && a.success == b.success && a.message == b.message &&
                   a.activated == b.activated && a.deactivated == b.deactivated);
}
#undef RSOI_SAME

using AllTypes = ::testing::Types<msg::Vector3, msg::Pose, msg::Twist, msg::Wrench, msg::Transform, msg::JointState,
                                  msg::OperatingState, msg::StateCommand, msg::ContactEvent, msg::TissueEstimate,
                                  msg::Image, msg::StereoImage, msg::CameraInfo, msg::PointCloud, msg::Polygon2D,
                                  msg::ModeCommand, msg::ModeAck>;

struct TypeNames {
  template <class T>
  static std::string GetName(int) {
    return std::string(T::kTypeName.substr(T::kTypeName.rfind('.') + 1));
  }
};

}  // namespace rsoi::framework::dds::testing
