#pragma once
/// @file
/// A calibrated stereo pair: both cameras' intrinsics and distortion, the extrinsics, and the
/// rectification of cv::stereoRectify, stored as JSON (CameraInfo-like blocks per camera).

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rsoi/msg/vision.hpp"

namespace rsoi::stereo {

/// One camera as ROS sensor_msgs/CameraInfo describes it (row-major arrays).
struct CameraModel {
  cv::Matx33d k = cv::Matx33d::eye();    ///< intrinsics of the raw image
  std::vector<double> d;                 ///< plumb_bob distortion (k1 k2 p1 p2 k3)
  cv::Matx33d r = cv::Matx33d::eye();    ///< rectification rotation (raw camera -> rectified)
  cv::Matx34d p = cv::Matx34d::zeros();  ///< projection of the rectified camera
};

struct StereoCalibration {
  cv::Size image_size;
  CameraModel left;
  CameraModel right;
  cv::Matx33d rotation = cv::Matx33d::eye();  ///< right camera from left camera (cv::stereoCalibrate R)
  cv::Vec3d translation;                      ///< right camera from left camera (m)
  double baseline_m = 0.0;                    ///< |translation|, also -P_right(0,3) / P_right(0,0)
  double rms_px = 0.0;                        ///< stereo reprojection RMS
  double left_rms_px = 0.0;                   ///< single-camera reprojection RMS
  double right_rms_px = 0.0;
  int pairs_used = 0;
  double square_size_m = 0.0;

  /// The left camera as a CameraInfo message (raw intrinsics and distortion, R1, P1, baseline).
  msg::CameraInfo LeftCameraInfo() const;
  /// The right camera likewise (R2, P2 with P2(0,3) = -fx B).
  msg::CameraInfo RightCameraInfo() const;
};

/// Writes `c` as JSON. Throws std::runtime_error when the file cannot be written.
void SaveCalibration(const StereoCalibration& c, const std::filesystem::path& file);
/// Reads a file written by SaveCalibration. Throws std::runtime_error naming the file and the
/// JSON pointer of a missing or malformed value.
StereoCalibration LoadCalibration(const std::filesystem::path& file);

struct ChessboardOptions {
  cv::Size inner_corners{9, 6};
  double square_size_m = 0.025;
};

/// Chessboard corners found in one image pair (both or neither).
struct ChessboardDetection {
  std::vector<std::vector<cv::Point2f>> left;
  std::vector<std::vector<cv::Point2f>> right;
  std::vector<std::string> used;      ///< names of the pairs used
  std::vector<std::string> rejected;  ///< names of pairs where a board was not found in both
  cv::Size image_size;
};

/// Finds the board in every pair (cv::findChessboardCorners + cv::cornerSubPix). Throws
/// std::runtime_error for unreadable images or pairs of different sizes.
ChessboardDetection DetectChessboards(const std::vector<std::filesystem::path>& left,
                                      const std::vector<std::filesystem::path>& right,
                                      const ChessboardOptions& options);

/// cv::calibrateCamera for each camera, then cv::stereoCalibrate (intrinsics as a guess) and
/// cv::stereoRectify (CALIB_ZERO_DISPARITY, alpha 0). Throws when fewer than 3 pairs were found.
StereoCalibration CalibrateStereo(const ChessboardDetection& detection, const ChessboardOptions& options);

}  // namespace rsoi::stereo
