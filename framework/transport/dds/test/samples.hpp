#pragma once
// Distinctive values of every standard message and an exact comparison, for round-trip tests.
#include <gtest/gtest.h>

#include <numeric>

#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/text.hpp"

namespace rsoi::framework::dds::testing {

inline msg::Header Head(std::uint64_t seq) {
  return {1'234'567'890'123 + static_cast<TimeNs>(seq), "frame_" + std::to_string(seq), seq};
}

/// A distinctive value of T: hand-written below for the wave-1 types (an oracle independent of
/// the field lists), the SDK's generated sample otherwise.
template <class T>
T Sample() {
  T value;
  (void)msg::FillSample(TypeOpsOf<T>(), &value, 7, 1'234'567'890'123);
  return value;
}

template <>
inline msg::Vector3 Sample() {
  return {Head(1), {1.5, -2.25, 3e-9}};
}
template <>
inline msg::Pose Sample() {
  return {Head(2), {0.1, 0.2, -0.3}, Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()))};
}
template <>
inline msg::Twist Sample() {
  return {Head(3), {1, 2, 3}, {-4, -5, -6}};
}
template <>
inline msg::Wrench Sample() {
  return {Head(4), {0.5, -1.5, 2.5}, {1e-3, -2e-3, 3e-3}};
}
template <>
inline msg::Transform Sample() {
  return {Head(5), "tool_tip", {0.01, 0.02, 0.03}, Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5)};
}
template <>
inline msg::JointState Sample() {
  return {Head(6), {"j1", "j2", "j3"}, {0.1, 0.2, 0.3}, {1, 2, 3}, {-1, -2, -3}};
}
template <>
inline msg::OperatingState Sample() {
  return {Head(7), msg::OperatingState::State::kPaused, true, true};
}
template <>
inline msg::StateCommand Sample() {
  return {Head(8), msg::StateCommand::Command::kResume};
}
template <>
inline msg::ContactEvent Sample() {
  return {Head(9), true, {0.01, -0.02, 0.05}, 1.75};
}
template <>
inline msg::TissueEstimate Sample() {
  return {Head(10), "hunt_crossley",  {"k", "b", "n", "a0"}, {120.0, 3.5, 1.4, -0.2}, 120.0, 0.85, true, 0.012,
          true,     {0.03, 0.04, 0.0}};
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
inline msg::Image Sample() {
  return MakeImage(64, 48, 7);
}
template <>
inline msg::StereoImage Sample() {
  return {Head(12), MakeImage(32, 24, 1), MakeImage(32, 24, 2)};
}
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
inline msg::PointCloud Sample() {
  return MakeCloud(1000, true);
}
template <>
inline msg::Polygon2D Sample() {
  return {Head(15), {{1, 2}, {3, 4}, {5, -6}}};
}
template <>
inline msg::ModeCommand Sample() {
  return {Head(16), "palpation", 42};
}
template <>
inline msg::ModeAck Sample() {
  return {Head(17), 42, "palpation", "teleoperation", true, "ok", {"estimator", "overlay"}, {"fixture"}};
}

// --- exact comparison: field by field, from the field list -----------------------------------
template <Message T>
::testing::AssertionResult Same(const T& a, const T& b) {
  if (msg::Equal(a, b)) return ::testing::AssertionSuccess();
  std::string ja;
  std::string jb;
  (void)msg::AppendJson(TypeOpsOf<T>(), &a, ja);
  (void)msg::AppendJson(TypeOpsOf<T>(), &b, jb);
  return ::testing::AssertionFailure() << T::kTypeName << " differs:\n  " << ja << "\n  " << jb;
}

template <class... T>
::testing::Types<T...> GtestTypes(msg::TypeList<T...>);
/// Every standard type (rsoi/msg/all.hpp's list).
using AllTypes = decltype(GtestTypes(msg::StandardTypeList{}));

struct TypeNames {
  template <class T>
  static std::string GetName(int) {
    return std::string(T::kTypeName.substr(T::kTypeName.rfind('.') + 1));
  }
};

}  // namespace rsoi::framework::dds::testing
