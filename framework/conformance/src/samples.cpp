// Conformance samples: the SDK's generic sample of each type (from its field list), then the
// semantic rules a field list cannot express — a pixel buffer of height x stride bytes for its
// encoding, intrinsics that match the image, unit normals, a command that lets a robot move.
#include "samples.hpp"

#include <cstring>
#include <memory>
#include <vector>

#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"

namespace rsoi::testing::detail {
namespace {

constexpr std::uint32_t kWidth = 64;
constexpr std::uint32_t kHeight = 48;

void Coherent(msg::Image& m) {
  static const auto pixels = std::make_shared<const std::vector<std::uint8_t>>(kWidth * kHeight * 3, std::uint8_t{128});
  m.width = kWidth;
  m.height = kHeight;
  m.stride = kWidth * 3;
  if (m.encoding != "rgb8") m.encoding = "rgb8";
  m.data = pixels;
}

void Coherent(msg::CameraInfo& m) {
  m.width = kWidth;
  m.height = kHeight;
  if (m.distortion_model != "plumb_bob") m.distortion_model = "plumb_bob";
  m.d.clear();  // a rectified camera
  m.k = {50, 0, 32, 0, 50, 24, 0, 0, 1};
  m.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.p = {50, 0, 32, 0, 0, 50, 24, 0, 0, 0, 1, 0};
  m.baseline_m = 0.005;
}

void Coherent(msg::PointCloud& m) {
  static const auto cloud = [] {
    auto d = std::make_shared<msg::PointCloudData>();
    for (int i = 0; i < 1000; ++i) {
      const int row = i / 40;  // a 40-point-wide grid
      d->xyz.emplace_back(0.001f * static_cast<float>(i % 40), 0.001f * static_cast<float>(row), 0.1f);
      d->normals.emplace_back(0.0f, 0.0f, -1.0f);
      d->row.push_back(i / 40);
      d->col.push_back(i % 40);
    }
    return std::shared_ptr<const msg::PointCloudData>(d);
  }();
  m.data = cloud;
}

template <class T>
bool Finish(const TypeOps& type, void* value) {
  if (std::strcmp(type.name, T::kTypeName.data()) != 0 || type.version != T::kTypeVersion) return false;
  T& m = *static_cast<T*>(value);
  if constexpr (std::is_same_v<T, msg::StereoImage>) {
    Coherent(m.left);
    Coherent(m.right);
  } else if constexpr (std::is_same_v<T, msg::StateCommand>) {
    m.command = msg::StateCommand::Command::kEnable;
  } else {
    Coherent(m);
  }
  return true;
}

}  // namespace

const TypeOps* StandardType(std::string_view full_name) { return msg::StandardTypeOps(full_name); }

bool FillSample(const TypeOps& type, void* value, std::uint64_t k, TimeNs now) {
  if (!msg::FillSample(type, value, k, now)) return false;
  (void)(Finish<msg::Image>(type, value) || Finish<msg::StereoImage>(type, value) ||
         Finish<msg::CameraInfo>(type, value) || Finish<msg::PointCloud>(type, value) ||
         Finish<msg::StateCommand>(type, value));
  return true;
}

}  // namespace rsoi::testing::detail
