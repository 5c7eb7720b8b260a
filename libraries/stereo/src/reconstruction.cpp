#include "rsoi/stereo/reconstruction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace rsoi::stereo {
namespace {

std::string SizeText(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

RectifiedCamera RectifiedCamera::FromModel(const msg::StereoCameraModel& m) {
  RectifiedCamera c;
  c.fx = m.left().fx();
  c.cx = m.left().cx();
  c.fy = m.left().fy();
  c.cy = m.left().cy();
  c.baseline_m = m.baseline();
  const Eigen::Matrix3d rt = m.left().R().transpose();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) c.rect_to_camera(i, j) = rt(i, j);
  }
  return c;
}

RectifiedCamera RectifiedCamera::FromCameraInfo(const msg::CameraInfo& info) {
  return FromModel(msg::StereoCameraModel::FromLeft(info));
}

RectifiedCamera RectifiedCamera::FromCalibration(const StereoCalibration& cal) {
  // Baseline from P_right: -P2(0,3) / P2(0,0) (cv::stereoRectify with CALIB_ZERO_DISPARITY).
  return FromModel(msg::StereoCameraModel(cal.LeftCameraInfo(), cal.RightCameraInfo()));
}

Reconstruction::Reconstruction(const ReconstructionOptions& options, std::optional<StereoCalibration> calibration)
    : options_(options),
      calibration_(std::move(calibration)),
      matcher_(options.matcher),
      interpolator_(options.interpolation_distance) {
  if (options.interpolation_distance < 1 || options.interpolation_distance > 254) {
    throw std::invalid_argument("interpolation_distance: expected [1, 254] px, got " +
                                std::to_string(options.interpolation_distance));
  }
  if (!options.roi.empty() && options.roi.size() < 3) {
    throw std::invalid_argument("roi: expected at least 3 points (a polygon), got " +
                                std::to_string(options.roi.size()));
  }
  if (calibration_) Prepare(calibration_->image_size);
}

void Reconstruction::Prepare(cv::Size size) {
  if (size == size_) return;
  size_ = size;
  mask_.create(size, CV_8UC1);
  if (options_.roi.empty()) {
    mask_.setTo(255);
  } else {
    mask_.setTo(0);
    cv::fillPoly(mask_, std::vector<std::vector<cv::Point>>{options_.roi}, cv::Scalar(255));
  }
  roi_box_ = cv::boundingRect(mask_);
  roi_pixels_ = cv::countNonZero(mask_);
  const int grow = options_.interpolation_distance;
  interp_box_ = cv::Rect(roi_box_.x - grow, roi_box_.y - grow, roi_box_.width + 2 * grow, roi_box_.height + 2 * grow) &
                cv::Rect(0, 0, size.width, size.height);
  // The left margin OpenCV cannot match matters only when the ROI reaches into it.
  const int margin =
      options_.matcher.min_disparity + NumDisparities(options_.matcher.min_disparity, options_.matcher.max_disparity);
  matcher_.set_full_width(options_.matcher.full_width && roi_box_.x < margin + options_.matcher.block_size);
  if (calibration_) {
    const auto& c = *calibration_;
    cv::initUndistortRectifyMap(c.left.k, c.left.d, c.left.r, c.left.p, size, CV_16SC2, map_left_[0], map_left_[1]);
    cv::initUndistortRectifyMap(c.right.k, c.right.d, c.right.r, c.right.p, size, CV_16SC2, map_right_[0],
                                map_right_[1]);
  }
}

FrameStats Reconstruction::Process(const cv::Mat& left, const cv::Mat& right, const RectifiedCamera& camera,
                                   cv::Mat& disparity, msg::PointCloudData& cloud) {
  if (left.size() != right.size() || left.type() != right.type() ||
      (left.type() != CV_8UC3 && left.type() != CV_8UC1)) {
    throw std::invalid_argument("expected left and right images of one size, both rgb8 or both mono8, got " +
                                SizeText(left.size()) + " and " + SizeText(right.size()));
  }
  if (calibration_ && left.size() != calibration_->image_size) {
    throw std::invalid_argument("expected " + SizeText(calibration_->image_size) + " images (the calibration's), got " +
                                SizeText(left.size()));
  }
  Prepare(left.size());
  const cv::Mat* l = &left;
  const cv::Mat* r = &right;
  if (calibration_) {
    cv::remap(left, rect_left_, map_left_[0], map_left_[1], cv::INTER_LINEAR);
    cv::remap(right, rect_right_, map_right_[0], map_right_[1], cv::INTER_LINEAR);
    l = &rect_left_;
    r = &rect_right_;
  }
  left_rgb_ = l;
  const cv::Mat* gl = l;
  const cv::Mat* gr = r;
  if (l->type() == CV_8UC3) {
    // Both images at once, one per thread.
    const cv::Mat* colour[2] = {l, r};
    cv::Mat* grey[2] = {&gray_left_, &gray_right_};
    cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& range) {
      for (int i = range.start; i < range.end; ++i) cv::cvtColor(*colour[i], *grey[i], cv::COLOR_RGB2GRAY);
    });
    gl = &gray_left_;
    gr = &gray_right_;
  }
  matcher_.Compute(*gl, *gr, disparity);
  FrameStats stats;
  stats.roi_pixels = roi_pixels_;
  if (options_.interpolate) {
    // Sources farther than the interpolation distance from the ROI cannot reach it: work on the
    // ROI's box grown by that distance only.
    cv::Mat d = disparity(interp_box_), m = mask_(interp_box_);
    stats.interpolated = interpolator_.Fill(d, m);
  }
  Reproject(disparity, camera, cloud);
  // One point per ROI pixel with a disparity; the interpolation fills ROI pixels only and never
  // changes a matched one.
  stats.matched = static_cast<int>(cloud.size()) - stats.interpolated;
  return stats;
}

void Reconstruction::Reproject(const cv::Mat& disparity, const RectifiedCamera& cam, msg::PointCloudData& cloud) {
  const cv::Rect box = roi_box_;
  // Two passes so every row writes its own slice: count per row, then fill in parallel.
  std::vector<int>& offsets = row_offsets_;
  offsets.assign(static_cast<std::size_t>(box.height) + 1, 0);
  cv::parallel_for_(cv::Range(0, box.height), [&](const cv::Range& rows) {
    for (int i = rows.start; i < rows.end; ++i) {
      const float* d = disparity.ptr<float>(box.y + i) + box.x;
      const std::uint8_t* m = mask_.ptr<std::uint8_t>(box.y + i) + box.x;
      int n = 0;
      for (int x = 0; x < box.width; ++x) n += (d[x] > 0.0f && m[x] != 0) ? 1 : 0;
      offsets[static_cast<std::size_t>(i) + 1] = n;
    }
  });
  for (std::size_t i = 1; i < offsets.size(); ++i) offsets[i] += offsets[i - 1];
  const auto total = static_cast<std::size_t>(offsets.back());
  cloud.xyz.resize(total);
  cloud.rgb.resize(total);
  cloud.row.resize(total);
  cloud.col.resize(total);
  cloud.normals.clear();
  // In float (the cloud's type): Z = fx B / d, X = Z (u - cx) / fx per column from a table,
  // Y = Z (v - cy) / fy per row.
  const auto fb = static_cast<float>(cam.fx * cam.baseline_m);
  const cv::Matx33f rot = cam.rect_to_camera;
  const bool rotate = cam.rect_to_camera != cv::Matx33d::eye();
  column_factor_.resize(static_cast<std::size_t>(box.width));
  for (int i = 0; i < box.width; ++i)
    column_factor_[static_cast<std::size_t>(i)] = static_cast<float>((box.x + i - cam.cx) / cam.fx);
  const cv::Mat& image = *left_rgb_;
  const bool colour = image.type() == CV_8UC3;
  cv::parallel_for_(cv::Range(0, box.height), [&](const cv::Range& rows) {
    for (int i = rows.start; i < rows.end; ++i) {
      const int y = box.y + i;
      const float* __restrict d = disparity.ptr<float>(y) + box.x;
      const std::uint8_t* __restrict m = mask_.ptr<std::uint8_t>(y) + box.x;
      const std::uint8_t* __restrict px = image.ptr<std::uint8_t>(y) + (colour ? 3 * box.x : box.x);
      const float* __restrict cf = column_factor_.data();
      auto k = static_cast<std::size_t>(offsets[static_cast<std::size_t>(i)]);
      Eigen::Vector3f* __restrict xyz = cloud.xyz.data();
      std::array<std::uint8_t, 3>* __restrict rgb = cloud.rgb.data();
      std::int32_t* __restrict row = cloud.row.data();
      std::int32_t* __restrict col = cloud.col.data();
      const auto yn = static_cast<float>((y - cam.cy) / cam.fy);
      for (int x = 0; x < box.width; ++x) {
        if (!(d[x] > 0.0f) || m[x] == 0) continue;
        const float z = fb / d[x];
        cv::Vec3f p(z * cf[x], z * yn, z);
        if (rotate) p = rot * p;
        xyz[k] = Eigen::Vector3f(p[0], p[1], p[2]);
        if (colour) {
          rgb[k] = {px[3 * x], px[3 * x + 1], px[3 * x + 2]};
        } else {
          rgb[k] = {px[x], px[x], px[x]};
        }
        row[k] = y;
        col[k] = box.x + x;
        ++k;
      }
    }
  });
}

}  // namespace rsoi::stereo
