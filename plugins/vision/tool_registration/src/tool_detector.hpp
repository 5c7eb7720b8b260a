#pragma once
/// @file
/// Finds the palpation tool's tip (a grey sphere) in an rgb8 image and triangulates it from a
/// rectified stereo pair.

#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace rsoi::tool_registration {

struct DetectorOptions {
  int max_chroma = 24;      ///< max(r,g,b) - min(r,g,b) of a tool pixel, grey levels
  int min_value = 40;       ///< max(r,g,b) of a tool pixel
  int min_area_px = 12;     ///< smallest blob accepted
  double min_fill = 0.7;    ///< blob area / area of the ellipse inscribed in its bounding box
  double max_aspect = 1.3;  ///< bounding box width/height (or height/width)
};

struct Blob {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< pixel (u = column, v = row)
  int area = 0;
  cv::Rect box;
};

/// The largest low-chroma blob that looks like a whole sphere (round, not touching the border),
/// or nullopt. `scratch` holds reusable buffers.
std::optional<Blob> DetectTool(const cv::Mat& rgb, const DetectorOptions& options);

}  // namespace rsoi::tool_registration
