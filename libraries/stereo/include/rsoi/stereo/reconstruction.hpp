#pragma once
/// @file
/// The whole per-frame reconstruction: (rectify) -> grey -> disparity -> hole interpolation over
/// the region of interest -> 3D points in the left camera frame with colour and pixel row/col.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "rsoi/msg/camera_model.hpp"
#include "rsoi/msg/vision.hpp"
#include "rsoi/stereo/calibration.hpp"
#include "rsoi/stereo/disparity.hpp"

namespace rsoi::stereo {

/// The rectified left camera: x = fx (X/Z) + cx, y = fy (Y/Z) + cy; disparity d = fx B / Z.
struct RectifiedCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double baseline_m = 0;
  /// Rotation from the rectified left camera to the (raw) left camera frame, R1^T; identity for
  /// a pair that was rectified already.
  cv::Matx33d rect_to_camera = cv::Matx33d::eye();

  /// The numbers of the SDK's stereo model (rsoi/msg/camera_model.hpp: P, baseline, R^T).
  static RectifiedCamera FromModel(const msg::StereoCameraModel& model);
  /// From an RSOI CameraInfo (StereoCameraModel::FromLeft). Throws std::invalid_argument with the
  /// model's message when P or the baseline is unusable.
  static RectifiedCamera FromCameraInfo(const msg::CameraInfo& info);
  /// From both cameras of a calibration; the baseline is -P_right(0,3) / P_right(0,0).
  static RectifiedCamera FromCalibration(const StereoCalibration& c);
};

struct ReconstructionOptions {
  MatcherOptions matcher;
  bool interpolate = true;
  int interpolation_distance = 20;  ///< px, along each of the 8 directions
  /// Region of interest in image coordinates (x = column, y = row); empty: the whole image.
  std::vector<cv::Point> roi;
};

struct FrameStats {
  int roi_pixels = 0;
  int matched = 0;       ///< ROI pixels with a disparity from the matcher
  int interpolated = 0;  ///< ROI pixels filled by the interpolation
};

class Reconstruction {
 public:
  explicit Reconstruction(const ReconstructionOptions& options,
                          std::optional<StereoCalibration> calibration = std::nullopt);

  /// left, right: CV_8UC3 (RGB order) or CV_8UC1, one size (the calibration's, when given).
  /// Writes `disparity` (CV_32FC1 of the rectified left image, px, 0 = none; interpolated inside
  /// the ROI only) and `cloud` (cleared, then the ROI's points, row-major) and returns counts.
  /// Throws std::invalid_argument for images that do not fit.
  FrameStats Process(const cv::Mat& left, const cv::Mat& right, const RectifiedCamera& camera, cv::Mat& disparity,
                     msg::PointCloudData& cloud);

  const std::optional<StereoCalibration>& calibration() const { return calibration_; }
  const cv::Mat& mask() const { return mask_; }
  const cv::Mat& rectified_left() const { return *left_rgb_; }

 private:
  void Prepare(cv::Size size);
  void Reproject(const cv::Mat& disparity, const RectifiedCamera& camera, msg::PointCloudData& cloud);

  ReconstructionOptions options_;
  std::optional<StereoCalibration> calibration_;
  DisparityMatcher matcher_;
  HoleInterpolator interpolator_;
  cv::Size size_;
  cv::Mat mask_;
  cv::Rect roi_box_, interp_box_;
  int roi_pixels_ = 0;
  cv::Mat map_left_[2], map_right_[2];
  cv::Mat rect_left_, rect_right_, gray_left_, gray_right_;
  const cv::Mat* left_rgb_ = &rect_left_;
  std::vector<int> row_offsets_;
  std::vector<float> column_factor_;  ///< (u - cx) / fx over the ROI's box
};

}  // namespace rsoi::stereo
