#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rsoi/msg/header.hpp"

namespace rsoi::msg {

/// An image whose pixels live in a shared, immutable buffer: copying an Image (and so passing it
/// through an intra-process connection) never copies pixels.
struct Image {
  RSOI_MESSAGE_TYPE("rsoi.msg.Image", 1);
  Header header;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t stride = 0;  ///< bytes per row
  std::string encoding;      ///< "rgb8", "bgr8", "rgba8", "mono8", "mono16", "32FC1"
  std::shared_ptr<const std::vector<std::uint8_t>> data;

  bool empty() const { return !data || data->empty(); }
  RSOI_FIELDS(Image, header, width, height, stride, encoding, data);
};

struct StereoImage {
  RSOI_MESSAGE_TYPE("rsoi.msg.StereoImage", 1);
  Header header;
  Image left;
  Image right;
  RSOI_FIELDS(StereoImage, header, left, right);
};

/// Pinhole camera model, row-major like ROS sensor_msgs/CameraInfo.
struct CameraInfo {
  RSOI_MESSAGE_TYPE("rsoi.msg.CameraInfo", 1);
  Header header;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::string distortion_model = "plumb_bob";
  std::vector<double> d;                               ///< distortion coefficients
  std::array<double, 9> k{};                           ///< intrinsics
  std::array<double, 9> r{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< rectification
  std::array<double, 12> p{};                          ///< projection
  double baseline_m = 0.0;                             ///< stereo baseline (m), 0 for a single camera
  RSOI_FIELDS(CameraInfo, header, width, height, distortion_model, d, k, r, p, baseline_m);
};

/// Points of a cloud, struct-of-arrays; optional arrays are empty or of size().
struct PointCloudData {
  std::vector<Eigen::Vector3f> xyz;              ///< m
  std::vector<Eigen::Vector3f> normals;          ///< unit, optional
  std::vector<std::array<std::uint8_t, 3>> rgb;  ///< optional
  std::vector<std::int32_t> row;                 ///< source image row, optional
  std::vector<std::int32_t> col;                 ///< source image column, optional
  std::size_t size() const { return xyz.size(); }
  RSOI_FIELDS(PointCloudData, xyz, normals, rgb, row, col);
};

/// A point cloud in header.frame_id; the points are shared and immutable (zero-copy).
struct PointCloud {
  RSOI_MESSAGE_TYPE("rsoi.msg.PointCloud", 1);
  Header header;
  std::shared_ptr<const PointCloudData> data;
  std::size_t size() const { return data ? data->size() : 0; }
  RSOI_FIELDS(PointCloud, header, data);
};

/// A closed polygon in image coordinates (pixels, x = column, y = row).
struct Polygon2D {
  RSOI_MESSAGE_TYPE("rsoi.msg.Polygon2D", 1);
  Header header;
  std::vector<Eigen::Vector2d> points;
  RSOI_FIELDS(Polygon2D, header, points);
};

}  // namespace rsoi::msg
