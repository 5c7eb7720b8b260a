#pragma once
/// @file
/// Disparity from a rectified grey image pair (SCIENCE §6, dissertation 4.2.6.2-4.2.6.3): optional
/// Gaussian low-pass, OpenCV's SAD block matcher (cv::StereoBM, whose x-Sobel pre-filter is the
/// edge enhancement) or semi-global matcher (cv::StereoSGBM), and the 8-direction hole
/// interpolation. Every buffer is kept between frames: in steady state (same image size) no
/// per-frame allocation happens here beyond what OpenCV's matchers do inside compute().

#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace rsoi::stereo {

enum class MatcherKind : std::uint8_t { kBlockMatching, kSemiGlobal };

struct MatcherOptions {
  MatcherKind kind = MatcherKind::kBlockMatching;
  int block_size = 13;           ///< SAD window (odd)
  int min_disparity = 1;         ///< px
  int max_disparity = 200;       ///< px, inclusive; see NumDisparities()
  double lowpass_sigma = 1.0;    ///< Gaussian low-pass (px) before matching, 0 = off
  bool prefilter_xsobel = true;  ///< BM: x-Sobel edge enhancement, else normalised response
  int prefilter_size = 9;        ///< BM, normalised response only
  int prefilter_cap = 31;
  int texture_threshold = 10;  ///< BM
  int uniqueness_ratio = 0;    ///< percent; 0 = off (the left-right check rejects ambiguous matches)
  int speckle_window =
      100;  ///< px, 0 = off (BM: filtered in parallel row bands; a region cut by a band edge counts per band)
  int speckle_range = 2;    ///< px of disparity within a speckle
  int disp12_max_diff = 1;  ///< left-right check (px), < 0 = off
  /// OpenCV leaves the left-most min + num disparities columns unmatched (the full range does
  /// not fit there). Padding both images on the left with black lets every column be matched
  /// over the disparities that fit (d <= x); a match reaching into the padding is discarded.
  /// Reconstruction turns it off when the region of interest lies right of that margin.
  bool full_width = true;
  /// BM with full_width: the margin (the columns x < min + num disparities - 1 + block / 2 that
  /// a whole-image StereoBM leaves out) is matched in three parts: its first
  /// margin_full_resolution_left columns at full resolution over the disparities that fit there
  /// (d <= x, cheap) on a crop of both images, black left of them; its last
  /// margin_full_resolution_right columns (next to the matched region) by the whole-image
  /// StereoBM itself, both images padded by that many black columns; and the columns between on
  /// a crop of both images halved (cv::resize, INTER_AREA) over half the range, with a window
  /// of block / 2 (odd, >= 5) and no uniqueness check, whose disparities are doubled into each
  /// half-resolution pixel's 2 x 2 block: ~4 ms less CPU at 1280 x 768, 0.2 points more bad
  /// pixels on Aloe. false (the default): the whole margin at full resolution (both images padded
  /// on the left over the whole range, as SGBM always is).
  bool half_resolution_margin = false;
  int margin_full_resolution_left = 96;
  int margin_full_resolution_right = 22;
  int sgbm_mode = cv::StereoSGBM::MODE_SGBM;
  int sgbm_p1 = 0;  ///< 0: 8 * block_size^2
  int sgbm_p2 = 0;  ///< 0: 32 * block_size^2
};

/// OpenCV searches numDisparities values from min_disparity, a multiple of 16: the configured
/// range [min, max] is rounded up to the next multiple of 16 (200 values [1, 200] -> 208), and
/// disparities above `max` are discarded, so the result honours [min, max] exactly.
int NumDisparities(int min_disparity, int max_disparity);

/// Throws std::invalid_argument naming the bad option.
void CheckOptions(const MatcherOptions& o);

/// cv::filterSpeckles for CV_16SC1, the same result (tested): 4-connected regions of pixels
/// other than `new_value` whose neighbours differ by at most `max_diff` are labelled in one
/// raster pass with a union-find instead of a flood fill per region, and those of at most
/// `max_size` pixels are set to `new_value`. Its buffers are kept between calls.
class SpeckleFilter {
 public:
  void Apply(cv::Mat& image, int new_value, int max_size, int max_diff);

 private:
  std::vector<std::int32_t> labels_, parent_, size_;
  std::vector<std::uint8_t> small_;
};

class DisparityMatcher {
 public:
  explicit DisparityMatcher(const MatcherOptions& options);
  /// left, right: CV_8UC1 of one size. disparity: CV_32FC1 in px, 0 where there is none.
  void Compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity);
  const MatcherOptions& options() const { return options_; }
  void set_full_width(bool on) { options_.full_width = on; }

 private:
  static cv::Ptr<cv::StereoBM> CreateBlockMatcher(const MatcherOptions& o);
  void MatchBands(const cv::Mat& l, const cv::Mat& r, int pad, int margin, cv::Mat& disparity);
  void ToPixels(int pad, int y0, int y1, cv::Mat& disparity) const;
  int MarginColumns(int cols) const;
  /// One part of the left margin, matched on its own crop of both images (padded on the left)
  /// at 1 / scale resolution.
  struct MarginPart {
    int scale = 1, x0 = 0, x1 = 0;  ///< gives the full-resolution columns [x0, x1)
    int pad = 0;                    ///< the crop's column of the (scaled) image's column 0
    cv::Ptr<cv::StereoBM> matcher;
    cv::Mat left, right, fixed_point;
  };
  int PrepareMargin(int margin);  ///< returns the number of parts (tasks)
  void MatchMarginPart(MarginPart& part, const cv::Mat& l, const cv::Mat& r);
  void UpsampleMargin(int pad, int y0, int y1);

  MatcherOptions options_;
  cv::Ptr<cv::StereoMatcher> matcher_;  ///< SGBM; BM runs per band (band_matchers_)
  std::vector<cv::Ptr<cv::StereoBM>> band_matchers_;
  std::vector<cv::Mat> band_out_;
  std::vector<std::pair<int, int>> sub_bands_;  ///< rows [first, second)
  cv::Mat blur_left_, blur_right_, padded_left_, padded_right_, fixed_point_;
  std::vector<SpeckleFilter> speckle_filters_;
  MarginPart margin_parts_[2];  ///< full resolution, half
};

/// Hole interpolation of SCIENCE §6: every pixel of `mask` (CV_8UC1, non-zero = region of
/// interest) without a disparity takes the mean of the nearest valid disparities found along the
/// 8 directions (up, down, left, right, diagonals) within `max_distance` pixels; a direction with
/// none is left out, a pixel with none stays 0. Sources are the disparities present before the
/// call (filled values never feed other holes). The points the dissertation averages lie on
/// neighbouring rays; averaging their disparities instead keeps the new point on its own pixel's
/// ray and the disparity image consistent with the cloud.
class HoleInterpolator {
 public:
  explicit HoleInterpolator(int max_distance = 20) : max_distance_(max_distance) {}
  /// Returns the number of pixels filled.
  int Fill(cv::Mat& disparity, const cv::Mat& mask);
  int max_distance() const { return max_distance_; }

 private:
  void SweepVertical(const cv::Mat& d, const cv::Mat& mask, bool downward, cv::Mat& sum, cv::Mat& count);
  int max_distance_;
  cv::Mat sum_[2], count_[2];
  std::vector<float> line_val_[2][3], line_dist_[2][3];
  std::vector<float> hole_[2];  ///< all bits set: a pixel to fill
};

}  // namespace rsoi::stereo
