#include "rsoi/stereo/disparity.hpp"

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace rsoi::stereo {
namespace {

constexpr std::uint8_t kNone = 255;  // "no valid pixel on this line yet" in a sweep

std::string Int(int v) { return std::to_string(v); }

}  // namespace

int NumDisparities(int min_disparity, int max_disparity) {
  const int n = max_disparity - min_disparity + 1;
  return (n + 15) / 16 * 16;
}

void CheckOptions(const MatcherOptions& o) {
  if (o.block_size < 5 || o.block_size > 255 || o.block_size % 2 == 0) {
    throw std::invalid_argument("block_size: expected an odd number in [5, 255], got " + Int(o.block_size));
  }
  if (o.min_disparity < 1) {
    throw std::invalid_argument("min_disparity: expected >= 1 (0 marks a pixel without disparity), got " +
                                Int(o.min_disparity));
  }
  if (o.max_disparity < o.min_disparity) {
    throw std::invalid_argument("max_disparity: expected >= min_disparity (" + Int(o.min_disparity) + "), got " +
                                Int(o.max_disparity));
  }
  if (o.prefilter_cap < 1 || o.prefilter_cap > 63) {
    throw std::invalid_argument("prefilter_cap: expected [1, 63], got " + Int(o.prefilter_cap));
  }
  if (o.prefilter_size < 5 || o.prefilter_size > 255 || o.prefilter_size % 2 == 0) {
    throw std::invalid_argument("prefilter_size: expected an odd number in [5, 255], got " + Int(o.prefilter_size));
  }
}

DisparityMatcher::DisparityMatcher(const MatcherOptions& o) : options_(o) {
  CheckOptions(o);
  const int n = NumDisparities(o.min_disparity, o.max_disparity);
  if (o.kind == MatcherKind::kBlockMatching) {
    auto bm = cv::StereoBM::create(n, o.block_size);
    bm->setMinDisparity(o.min_disparity);
    bm->setPreFilterType(o.prefilter_xsobel ? cv::StereoBM::PREFILTER_XSOBEL
                                            : cv::StereoBM::PREFILTER_NORMALIZED_RESPONSE);
    bm->setPreFilterSize(o.prefilter_size);
    bm->setPreFilterCap(o.prefilter_cap);
    bm->setTextureThreshold(o.texture_threshold);
    bm->setUniquenessRatio(o.uniqueness_ratio);
    // Speckles are removed below, in parallel bands (OpenCV's BM runs cv::filterSpeckles on one
    // thread after its parallel part).
    bm->setSpeckleWindowSize(0);
    bm->setDisp12MaxDiff(o.disp12_max_diff);
    matcher_ = bm;
  } else {
    const int area = o.block_size * o.block_size;
    matcher_ = cv::StereoSGBM::create(o.min_disparity, n, o.block_size, o.sgbm_p1 > 0 ? o.sgbm_p1 : 8 * area,
                                      o.sgbm_p2 > 0 ? o.sgbm_p2 : 32 * area, o.disp12_max_diff, o.prefilter_cap,
                                      o.uniqueness_ratio, o.speckle_window, o.speckle_range, o.sgbm_mode);
  }
}

void DisparityMatcher::Compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) {
  if (left.type() != CV_8UC1 || right.type() != CV_8UC1 || left.size() != right.size()) {
    throw std::invalid_argument("DisparityMatcher: expected two CV_8UC1 images of one size");
  }
  const cv::Mat* l = &left;
  const cv::Mat* r = &right;
  if (options_.lowpass_sigma > 0.0) {
    cv::GaussianBlur(left, blur_left_, {0, 0}, options_.lowpass_sigma);
    cv::GaussianBlur(right, blur_right_, {0, 0}, options_.lowpass_sigma);
    l = &blur_left_;
    r = &blur_right_;
  }
  int pad = 0;
  if (options_.full_width) {
    pad = options_.min_disparity + NumDisparities(options_.min_disparity, options_.max_disparity);
    cv::copyMakeBorder(*l, padded_left_, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::copyMakeBorder(*r, padded_right_, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
    l = &padded_left_;
    r = &padded_right_;
  }
  matcher_->compute(*l, *r, fixed_point_);
  if (options_.kind == MatcherKind::kBlockMatching && options_.speckle_window > 0) {
    const int bands = std::max(1, std::min(cv::getNumThreads(), left.rows / 64));
    speckle_buffers_.resize(static_cast<std::size_t>(bands));
    cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& range) {
      for (int b = range.start; b < range.end; ++b) {
        const int y0 = left.rows * b / bands, y1 = left.rows * (b + 1) / bands;
        cv::Mat band = fixed_point_(cv::Rect(pad, y0, left.cols, y1 - y0));
        cv::filterSpeckles(band, (options_.min_disparity - 1) * cv::StereoMatcher::DISP_SCALE, options_.speckle_window,
                           options_.speckle_range * cv::StereoMatcher::DISP_SCALE,
                           speckle_buffers_[static_cast<std::size_t>(b)]);
      }
    });
  }
  disparity.create(left.size(), CV_32FC1);
  const int lo = options_.min_disparity * cv::StereoMatcher::DISP_SCALE;
  const int hi = options_.max_disparity * cv::StereoMatcher::DISP_SCALE;
  constexpr float kScale = 1.0f / static_cast<float>(cv::StereoMatcher::DISP_SCALE);
  cv::parallel_for_(cv::Range(0, left.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const std::int16_t* in = fixed_point_.ptr<std::int16_t>(y) + pad;
      float* out = disparity.ptr<float>(y);
      for (int x = 0; x < left.cols; ++x) {
        const int v = in[x];
        // x * 16: the match must lie inside the right image (not in the padding).
        out[x] = (v < lo || v > hi || v > x * cv::StereoMatcher::DISP_SCALE) ? 0.0f : static_cast<float>(v) * kScale;
      }
    }
  });
}

void HoleInterpolator::SweepVertical(const cv::Mat& d, const cv::Mat& mask, bool downward, cv::Mat& sum,
                                     cv::Mat& count) {
  const int w = d.cols;
  const int s = downward ? 0 : 1;
  const int limit = max_distance_;
  // Per direction (source column offset -1, 0, +1) the nearest valid disparity on the line
  // through each column of the current row and its distance in steps (saturating at kNone);
  // two rows, swapped. The loops are branch-free so that the compiler vectorises them.
  for (int j = 0; j < 3; ++j) {
    line_val_[s][j].assign(2 * static_cast<std::size_t>(w), 0.0f);
    line_dist_[s][j].assign(2 * static_cast<std::size_t>(w), kNone);
  }
  hole_[s].resize(static_cast<std::size_t>(w));
  std::uint8_t* hole = hole_[s].data();
  int cur = 0;
  for (int step = 0; step < d.rows; ++step) {
    const int y = downward ? step : d.rows - 1 - step;
    float* sum_row = sum.ptr<float>(y);
    std::uint8_t* count_row = count.ptr<std::uint8_t>(y);
    const float* row = d.ptr<float>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      hole[x] = static_cast<std::uint8_t>((row[x] == 0.0f) & (m[x] != 0));
      sum_row[x] = 0.0f;
      count_row[x] = 0;
    }
    const int prev = 1 - cur;
    const float* src = step == 0 ? nullptr : d.ptr<float>(downward ? y - 1 : y + 1);
    for (int j = 0; j < 3; ++j) {
      const int dx = j - 1;
      float* val = line_val_[s][j].data() + static_cast<std::size_t>(cur) * w;
      std::uint8_t* dist = line_dist_[s][j].data() + static_cast<std::size_t>(prev) * w;
      std::uint8_t* out_dist = line_dist_[s][j].data() + static_cast<std::size_t>(cur) * w;
      const float* pval = line_val_[s][j].data() + static_cast<std::size_t>(prev) * w;
      const int x0 = std::max(0, -dx);
      const int x1 = std::min(w, w - dx);
      if (src == nullptr) {
        std::fill(out_dist, out_dist + w, kNone);
      } else {
        if (x0 > 0) out_dist[0] = kNone;
        if (x1 < w) out_dist[w - 1] = kNone;
        for (int x = x0; x < x1; ++x) {
          const float v = src[x + dx];
          const bool valid = v > 0.0f;
          val[x] = valid ? v : pval[x + dx];
          const int next = std::min<int>(dist[x + dx] + 1, kNone);
          out_dist[x] = static_cast<std::uint8_t>(valid ? 1 : next);
        }
      }
      for (int x = 0; x < w; ++x) {
        const bool use = (hole[x] != 0) & (out_dist[x] <= limit);
        sum_row[x] += use ? val[x] : 0.0f;
        count_row[x] = static_cast<std::uint8_t>(count_row[x] + (use ? 1 : 0));
      }
    }
    cur = prev;
  }
}

int HoleInterpolator::Fill(cv::Mat& d, const cv::Mat& mask) {
  if (d.type() != CV_32FC1 || mask.type() != CV_8UC1 || d.size() != mask.size()) {
    throw std::invalid_argument("HoleInterpolator: expected a CV_32FC1 disparity and a CV_8UC1 mask of its size");
  }
  if (max_distance_ < 1 || max_distance_ > 254)
    throw std::invalid_argument("HoleInterpolator: max_distance in [1, 254]");
  for (int s = 0; s < 2; ++s) {
    sum_[s].create(d.size(), CV_32FC1);
    count_[s].create(d.size(), CV_8UC1);
  }
  // Sources above and sources below, one task each; then left/right and the mean, row by row.
  cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& r) {
    for (int s = r.start; s < r.end; ++s) SweepVertical(d, mask, s == 0, sum_[s], count_[s]);
  });
  std::atomic<int> filled{0};
  const int w = d.cols;
  const int limit = max_distance_;
  cv::parallel_for_(cv::Range(0, d.rows), [&](const cv::Range& rows) {
    int n = 0;
    for (int y = rows.start; y < rows.end; ++y) {
      float* row = d.ptr<float>(y);
      const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
      float* s0 = sum_[0].ptr<float>(y);
      std::uint8_t* c0 = count_[0].ptr<std::uint8_t>(y);
      const float* s1 = sum_[1].ptr<float>(y);
      const std::uint8_t* c1 = count_[1].ptr<std::uint8_t>(y);
      int last = -1;  // nearest valid column to the left
      for (int x = 0; x < w; ++x) {
        if (row[x] > 0.0f) {
          last = x;
        } else if (m[x] != 0) {
          s0[x] += s1[x];
          c0[x] = static_cast<std::uint8_t>(c0[x] + c1[x]);
          if (last >= 0 && x - last <= limit) {
            s0[x] += row[last];
            ++c0[x];
          }
        }
      }
      last = -1;  // nearest valid column to the right; holes are written as they are passed
      for (int x = w - 1; x >= 0; --x) {
        if (row[x] > 0.0f) {
          last = x;
          continue;
        }
        if (m[x] == 0) continue;
        if (last >= 0 && last - x <= limit) {
          s0[x] += row[last];
          ++c0[x];
        }
        if (c0[x] > 0) {
          row[x] = s0[x] / static_cast<float>(c0[x]);
          ++n;
        }
      }
    }
    filled += n;
  });
  return filled.load();
}

}  // namespace rsoi::stereo
