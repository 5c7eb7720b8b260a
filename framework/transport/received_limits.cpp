#include "transport/received_limits.hpp"

#include <fmt/format.h>

#include "common/limits.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/vision.hpp"

namespace rsoi::framework {

namespace {

/// Bytes per pixel of the encodings the runtime's plugins write; 0 for another (not checked).
std::size_t BytesPerPixel(std::string_view encoding) {
  if (encoding == "mono8" || encoding == "8UC1") return 1;
  if (encoding == "mono16" || encoding == "16UC1") return 2;
  if (encoding == "rgb8" || encoding == "bgr8" || encoding == "8UC3") return 3;
  if (encoding == "rgba8" || encoding == "bgra8" || encoding == "32FC1" || encoding == "8UC4") return 4;
  return 0;
}

std::string ImageProblem(const msg::Image& im, std::string_view what) {
  for (const auto& [name, v] : {std::pair{"width", im.width}, std::pair{"height", im.height}}) {
    if (v > kMaxImageDimension) {
      return fmt::format("{} {} {} is over the limit of {} pixels (kMaxImageDimension in {}; raise it there)", what,
                         name, v, kMaxImageDimension, kLimitsFile);
    }
  }
  if (im.empty()) return "";
  const std::size_t bpp = BytesPerPixel(im.encoding);
  if (bpp != 0 && std::size_t{im.stride} < std::size_t{im.width} * bpp) {
    return fmt::format("{} stride {} is less than a row of {} {} pixels ({} bytes)", what, im.stride, im.width,
                       im.encoding, std::size_t{im.width} * bpp);
  }
  const std::size_t expected = std::size_t{im.height} * im.stride;
  if (im.data->size() != expected) {
    return fmt::format("{} has {} bytes of pixels, expected height {} x stride {} = {}", what, im.data->size(),
                       im.height, im.stride, expected);
  }
  return "";
}

std::string CloudProblem(const msg::PointCloud& c) {
  if (!c.data) return "";
  const msg::PointCloudData& d = *c.data;
  const std::size_t n = d.size();
  if (n > kMaxCloudPoints) {
    return fmt::format("point cloud of {} points is over the limit of {} (kMaxCloudPoints in {}; raise it there)", n,
                       kMaxCloudPoints, kLimitsFile);
  }
  for (const auto& [name, size] : {std::pair{"normals", d.normals.size()}, std::pair{"rgb", d.rgb.size()},
                                   std::pair{"row", d.row.size()}, std::pair{"col", d.col.size()}}) {
    if (size != 0 && size != n) {
      return fmt::format("point cloud of {} points has {} {} (expected none or one a point)", n, size, name);
    }
  }
  return "";
}

}  // namespace

namespace {

std::string StructureProblem(const TypeOps& type, const void* value) {
  const std::string_view name = type.name;
  if (name == msg::Image::kTypeName) return ImageProblem(*static_cast<const msg::Image*>(value), "image");
  if (name == msg::StereoImage::kTypeName) {
    const auto& s = *static_cast<const msg::StereoImage*>(value);
    if (std::string why = ImageProblem(s.left, "left image"); !why.empty()) return why;
    return ImageProblem(s.right, "right image");
  }
  if (name == msg::PointCloud::kTypeName) return CloudProblem(*static_cast<const msg::PointCloud*>(value));
  return "";
}

}  // namespace

std::string ReceivedSampleProblem(const TypeOps& type, const void* value) {
  if (std::string why = StructureProblem(type, value); !why.empty()) return why;
  // Every value an instance writes is finite (the conformance suite checks it): a NaN or an
  // infinity from another process comes from a broken or hostile peer, and a robot must not be
  // commanded from it.
  if (std::string bad = msg::FirstNonFinite(type, value); !bad.empty())
    return bad + " (values written by instances are finite: the sender is broken or hostile)";
  return "";
}

}  // namespace rsoi::framework
