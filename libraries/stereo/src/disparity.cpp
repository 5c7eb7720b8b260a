#include "rsoi/stereo/disparity.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

namespace rsoi::stereo {
namespace {

const float kAllBits = std::bit_cast<float>(~0u);  // a float lane mask, set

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

cv::Ptr<cv::StereoBM> DisparityMatcher::CreateBlockMatcher(const MatcherOptions& o) {
  auto bm = cv::StereoBM::create(NumDisparities(o.min_disparity, o.max_disparity), o.block_size);
  bm->setMinDisparity(o.min_disparity);
  bm->setPreFilterType(o.prefilter_xsobel ? cv::StereoBM::PREFILTER_XSOBEL
                                          : cv::StereoBM::PREFILTER_NORMALIZED_RESPONSE);
  bm->setPreFilterSize(o.prefilter_size);
  bm->setPreFilterCap(o.prefilter_cap);
  bm->setTextureThreshold(o.texture_threshold);
  bm->setUniquenessRatio(o.uniqueness_ratio);
  // Speckles are removed per band, on the band's thread (OpenCV's BM runs cv::filterSpeckles on
  // one thread after its parallel part).
  bm->setSpeckleWindowSize(0);
  bm->setDisp12MaxDiff(o.disp12_max_diff);
  return bm;
}

DisparityMatcher::DisparityMatcher(const MatcherOptions& o) : options_(o) {
  CheckOptions(o);
  if (o.kind == MatcherKind::kSemiGlobal) {
    const int n = NumDisparities(o.min_disparity, o.max_disparity);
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
  // BM matches most of the left margin on its own (MatchMarginPart) and pads both images by the
  // margin's last columns only, which the whole image's StereoBM then matches over the whole
  // range (black where a match would lie left of the image); SGBM, or BM without
  // half_resolution_margin, pads by the whole margin, matched at full resolution.
  const bool half_margin =
      options_.full_width && options_.half_resolution_margin && options_.kind == MatcherKind::kBlockMatching;
  const int margin = half_margin ? MarginColumns(left.cols) : 0;
  const int seam = std::clamp(options_.margin_full_resolution_right, 0, margin);
  const int pad = !options_.full_width ? 0
                  : half_margin
                      ? seam
                      : options_.min_disparity + NumDisparities(options_.min_disparity, options_.max_disparity);
  // Low-pass (and pad) both images on two threads; with padding the blur writes straight into the
  // padded images, whose black border is written once.
  const cv::Mat* inputs[2] = {&left, &right};
  const bool blur = options_.lowpass_sigma > 0.0;
  if (pad > 0) {
    for (cv::Mat* m : {&padded_left_, &padded_right_}) {
      const cv::Size size(left.cols + pad, left.rows);
      if (m->size() != size || m->type() != CV_8UC1) {
        m->create(size, CV_8UC1);
        m->setTo(0);
      }
    }
  }
  cv::Mat* staged[2] = {pad > 0 ? &padded_left_ : &blur_left_, pad > 0 ? &padded_right_ : &blur_right_};
  if (blur || pad > 0) {
    cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i) {
        if (pad == 0) {
          cv::GaussianBlur(*inputs[i], *staged[i], {0, 0}, options_.lowpass_sigma);
          continue;
        }
        cv::Mat dst = (*staged[i])(cv::Rect(pad, 0, left.cols, left.rows));
        if (blur) {
          cv::GaussianBlur(*inputs[i], dst, {0, 0}, options_.lowpass_sigma);
        } else {
          inputs[i]->copyTo(dst);
        }
      }
    });
  }
  const cv::Mat& l = blur || pad > 0 ? *staged[0] : left;
  const cv::Mat& r = blur || pad > 0 ? *staged[1] : right;
  fixed_point_.create(l.size(), CV_16SC1);
  disparity.create(left.size(), CV_32FC1);
  if (options_.kind == MatcherKind::kBlockMatching) {
    MatchBands(l, r, pad, margin - seam, disparity);
  } else {
    matcher_->compute(l, r, fixed_point_);
    ToPixels(pad, 0, left.rows, disparity);
  }
}

void DisparityMatcher::ToPixels(int pad, int y0, int y1, cv::Mat& disparity) const {
  const int lo = options_.min_disparity * cv::StereoMatcher::DISP_SCALE;
  const int hi = options_.max_disparity * cv::StereoMatcher::DISP_SCALE;
  constexpr float kScale = 1.0f / static_cast<float>(cv::StereoMatcher::DISP_SCALE);
  const int w = disparity.cols;
  const cv::v_int32x4 vlo = cv::v_setall_s32(lo), vhi = cv::v_setall_s32(hi), step = cv::v_setall_s32(4 * 16);
  const cv::v_float32x4 vscale = cv::v_setall_f32(kScale);
  for (int y = y0; y < y1; ++y) {
    const std::int16_t* __restrict in = fixed_point_.ptr<std::int16_t>(y) + pad;
    float* __restrict out = disparity.ptr<float>(y);
    int x = 0;
    // Eight at a time; x * 16 per lane for the padding check.
    cv::v_int32x4 x16(0, 16, 32, 48);
    for (; x + 8 <= w; x += 8) {
      cv::v_int32x4 v[2];
      cv::v_expand(cv::v_load(in + x), v[0], v[1]);
      for (int h = 0; h < 2; ++h) {
        const cv::v_int32x4 outside = (v[h] < vlo) | (v[h] > vhi) | (v[h] > x16);
        const cv::v_float32x4 f = cv::v_cvt_f32(v[h]) * vscale;
        cv::v_store(out + x + 4 * h, cv::v_select(cv::v_reinterpret_as_f32(outside), cv::v_setzero_f32(), f));
        x16 += step;
      }
    }
    for (; x < w; ++x) {
      const int v = in[x];
      // x * 16: the match must lie inside the right image (not in the padding).
      const bool outside = (v < lo) | (v > hi) | (v > x * cv::StereoMatcher::DISP_SCALE);
      out[x] = outside ? 0.0f : static_cast<float>(v) * kScale;
    }
  }
}

int DisparityMatcher::MarginColumns(int cols) const {
  // The first column a whole-image StereoBM matches (OpenCV's getValidDisparityROI): the full
  // range and half a window must fit left of it.
  const int ndisp = NumDisparities(options_.min_disparity, options_.max_disparity);
  return std::min(cols, options_.min_disparity + ndisp - 1 + options_.block_size / 2);
}

int DisparityMatcher::PrepareMargin(int margin) {
  // Left to right: the columns that search only d <= x (cheap at full resolution), then the
  // halved images up to the columns the padded whole-image StereoBM matches.
  const int left = std::clamp(options_.margin_full_resolution_left, 0, margin);
  const int bounds[3] = {0, left, margin};
  for (int i = 0; i < 2; ++i) {
    margin_parts_[i].scale = i == 1 ? 2 : 1;
    margin_parts_[i].x0 = bounds[i];
    margin_parts_[i].x1 = bounds[i + 1];
  }
  return 2;  // an empty part is a task that returns at once
}

void DisparityMatcher::MatchMarginPart(MarginPart& p, const cv::Mat& l, const cv::Mat& r) {
  // The part's columns [x0, x1) at this scale are [c0, c1); a disparity there is at most its
  // column, so the search covers [min / scale, c1 - 1] at most (the range's upper end scaled).
  // Both images are cropped to the columns the search and the window reach, black where that
  // lies left of the image (OpenCV matches from column min + num - 1 + block / 2 of its input).
  if (p.x1 <= p.x0) return;
  const int s = p.scale;
  const int rows = l.rows / s;
  const int c0 = p.x0 / s, c1 = (p.x1 + s - 1) / s;
  const int block = s == 1 ? options_.block_size : std::max(5, (options_.block_size / s) | 1);
  const int min = options_.min_disparity / s;
  const int max = std::max(min, std::min((options_.max_disparity + s - 1) / s, c1 - 1));
  const int ndisp = NumDisparities(min, max);
  const int start = c0 - (min + ndisp - 1 + block / 2);  // image column of the crop's column 0
  const int first = std::max(0, start);
  const int end = std::min(l.cols / s, c1 + block / 2 + 2);  // the window's right half, the pre-filter
  const int black = first - start;
  p.pad = -start;
  if (rows <= block || end - first + black <= block + min + ndisp) {
    p.fixed_point.release();  // too small to match: the part stays empty
    return;
  }
  if (p.matcher.empty() || p.matcher->getNumDisparities() != ndisp || p.matcher->getBlockSize() != block) {
    MatcherOptions o = options_;
    o.block_size = block;
    // Halved, without the uniqueness check: on Aloe it rejects more right than wrong matches
    // there (21.51 % bad in all, 21.54 % with it).
    if (s > 1) o.uniqueness_ratio = 0;
    p.matcher = CreateBlockMatcher(o);
    p.matcher->setMinDisparity(min);
    p.matcher->setNumDisparities(ndisp);
  }
  const cv::Size size(black + end - first, rows);
  for (cv::Mat* m : {&p.left, &p.right}) {
    m->create(size, CV_8UC1);
    if (black > 0) (*m)(cv::Rect(0, 0, black, rows)).setTo(0);  // the black left border
  }
  const cv::Rect src(s * first, 0, s * (end - first), s * rows), dst(black, 0, end - first, rows);
  cv::Mat pl = p.left(dst), pr = p.right(dst);
  if (s == 1) {
    l(src).copyTo(pl);
    r(src).copyTo(pr);
  } else {
    // INTER_AREA at exactly 1/2: the mean of each 2 x 2 block.
    cv::resize(l(src), pl, dst.size(), 0, 0, cv::INTER_AREA);
    cv::resize(r(src), pr, dst.size(), 0, 0, cv::INTER_AREA);
  }
  p.matcher->compute(p.left, p.right, p.fixed_point);
}

void DisparityMatcher::UpsampleMargin(int pad, int y0, int y1) {
  // Each part's disparities, times its scale, into its pixels (at half resolution a 2 x 2
  // block each); an invalid one becomes the full-resolution matcher's invalid value (the speckle
  // filter's "none").
  const int filtered = (options_.min_disparity - 1) * cv::StereoMatcher::DISP_SCALE;
  for (const MarginPart& p : margin_parts_) {
    if (p.x1 <= p.x0) continue;
    if (p.fixed_point.empty()) {
      for (int y = y0; y < y1; ++y)
        std::fill(fixed_point_.ptr<std::int16_t>(y) + pad + p.x0, fixed_point_.ptr<std::int16_t>(y) + pad + p.x1,
                  filtered);
      continue;
    }
    const int s = p.scale;
    const int part_filtered = (p.matcher->getMinDisparity() - 1) * cv::StereoMatcher::DISP_SCALE;
    const int rows = p.fixed_point.rows;
    const int last = p.fixed_point.cols - p.pad - 1;  // the last image column (at this scale) in the crop
    for (int y = y0; y < y1; ++y) {
      const std::int16_t* __restrict in = p.fixed_point.ptr<std::int16_t>(std::min(y / s, rows - 1)) + p.pad;
      std::int16_t* __restrict out = fixed_point_.ptr<std::int16_t>(y) + pad;
      for (int x = p.x0; x < p.x1; ++x) {
        const int v = in[std::min(x / s, last)];
        out[x] = static_cast<std::int16_t>(v <= part_filtered ? filtered : s * v);
      }
    }
  }
}

void DisparityMatcher::MatchBands(const cv::Mat& l, const cv::Mat& r, int pad, int margin, cv::Mat& disparity) {
  // OpenCV's StereoBM cuts the image into stripes of ~120 rows, each matched with 7 rows of
  // context above and below, and runs them on its threads: 7 stripes of 768 rows on 2 threads
  // take 4 stripes' time. Here the image is cut into as many row bands as OpenCV has threads
  // (the speckle filter's bands, as before), each cut into sub-bands of two of OpenCV's
  // stripes, each matched by a StereoBM of its own. The sub-bands and the margin's
  // parts are tasks that OpenCV's threads take as they come free (balanced, whatever share of
  // the cores other processes leave us); then each band is speckle-filtered and converted. A
  // sub-band carries OpenCV's context rows (block / 2 + 1, the x-Sobel pre-filter's row
  // included), so every disparity is the one StereoBM gives on the whole image.
  const int rows = l.rows;
  const int bands = std::max(1, std::min(cv::getNumThreads(), rows / 64));
  const int context = options_.block_size / 2 + 1;
  const int ndisp = NumDisparities(options_.min_disparity, options_.max_disparity);
  // OpenCV's stripe height (stereobm.cpp: maxStripeSize) for these images.
  const bool shorts = options_.prefilter_cap <= 31 && options_.block_size <= 21;
  const double n0 = shorts ? 8e6 : 2e6;
  const int stripe =
      static_cast<int>(std::max(n0 / (static_cast<double>(l.cols) * ndisp), (options_.block_size - 1) * 10.0));
  // Two of OpenCV's stripes per sub-band (OpenCV cuts it in two inside, on the calling thread):
  // every call to compute() re-filters its context rows and sets up its buffers, and four calls
  // cost ~3 % of the BM less than eight (BM_StageCpuTimes), balanced all the same with the
  // margin's two tasks filling the gaps.
  const int sub_rows = 2 * std::max(8, stripe - 2 * context - 1);
  sub_bands_.clear();
  for (int b = 0; b < bands; ++b) {
    const int y0 = rows * b / bands, y1 = rows * (b + 1) / bands;
    const int parts = (y1 - y0 + sub_rows - 1) / sub_rows;
    for (int p = 0; p < parts; ++p)
      sub_bands_.push_back({y0 + (y1 - y0) * p / parts, y0 + (y1 - y0) * (p + 1) / parts});
  }
  const std::size_t total = sub_bands_.size();
  while (band_matchers_.size() < total) band_matchers_.push_back(CreateBlockMatcher(options_));
  band_out_.resize(std::max(band_out_.size(), total));
  speckle_filters_.resize(static_cast<std::size_t>(bands));
  // The margin's parts last: the smaller tasks fill the gaps at the end.
  const int margin_tasks = margin > 0 ? PrepareMargin(margin) : 0;
  cv::parallel_for_(cv::Range(0, static_cast<int>(total) + margin_tasks), [&](const cv::Range& range) {
    for (int t = range.start; t < range.end; ++t) {
      if (t >= static_cast<int>(total)) {
        const cv::Rect image(pad, 0, disparity.cols, rows);
        MatchMarginPart(margin_parts_[t - static_cast<int>(total)], l(image), r(image));
        continue;
      }
      const auto k = static_cast<std::size_t>(t);
      const int s0 = sub_bands_[k].first, s1 = sub_bands_[k].second;
      int c0 = std::max(0, s0 - context);
      const int c1 = std::min(rows, s1 + context);
      // The x-Sobel pre-filter works on row pairs and leaves the last row of an image with an
      // odd row count flat: the sub-band reaching the bottom keeps the image's parity.
      if (c1 == rows && (c1 - c0) % 2 != rows % 2 && c0 > 0) --c0;
      cv::Mat& out = band_out_[k];
      band_matchers_[k]->compute(l.rowRange(c0, c1), r.rowRange(c0, c1), out);
      out.rowRange(s0 - c0, s1 - c0).copyTo(fixed_point_.rowRange(s0, s1));
    }
  });
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& range) {
    for (int b = range.start; b < range.end; ++b) {
      const int y0 = rows * b / bands, y1 = rows * (b + 1) / bands;
      if (margin > 0) UpsampleMargin(pad, y0, y1);
      if (options_.speckle_window > 0) {
        cv::Mat band = fixed_point_(cv::Rect(pad, y0, disparity.cols, y1 - y0));
        speckle_filters_[static_cast<std::size_t>(b)].Apply(
            band, (options_.min_disparity - 1) * cv::StereoMatcher::DISP_SCALE, options_.speckle_window,
            options_.speckle_range * cv::StereoMatcher::DISP_SCALE);
      }
      ToPixels(pad, y0, y1, disparity);
    }
  });
}

void SpeckleFilter::Apply(cv::Mat& image, int new_value, int max_size, int max_diff) {
  CV_Assert(image.type() == CV_16SC1);
  const int w = image.cols, h = image.rows;
  labels_.resize(static_cast<std::size_t>(w) * h);
  parent_.assign(1, 0);
  size_.assign(1, 0);
  const auto find = [this](std::int32_t a) {
    while (parent_[static_cast<std::size_t>(a)] != a) {
      const std::int32_t up = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(a)])];
      parent_[static_cast<std::size_t>(a)] = up;  // path halving
      a = up;
    }
    return a;
  };
  // One raster pass: a pixel joins its left and upper neighbours' regions when it differs from
  // them by at most max_diff (cv::filterSpeckles' flood fill, which sees the same original
  // values: it only ever changes pixels of regions already labelled).
  for (int y = 0; y < h; ++y) {
    const std::int16_t* row = image.ptr<std::int16_t>(y);
    const std::int16_t* up = y > 0 ? image.ptr<std::int16_t>(y - 1) : nullptr;
    std::int32_t* lab = labels_.data() + static_cast<std::size_t>(y) * w;
    const std::int32_t* lab_up = lab - w;
    for (int x = 0; x < w; ++x) {
      const int v = row[x];
      if (v == new_value) {
        lab[x] = 0;
        continue;
      }
      std::int32_t l = 0;
      if (x > 0 && lab[x - 1] != 0 && std::abs(v - row[x - 1]) <= max_diff) l = lab[x - 1];
      if (up != nullptr && lab_up[x] != 0 && std::abs(v - up[x]) <= max_diff) {
        const std::int32_t u = lab_up[x];
        if (l == 0) {
          l = u;
        } else if (u != l) {
          const std::int32_t a = find(l), b = find(u);
          l = std::min(a, b);
          parent_[static_cast<std::size_t>(std::max(a, b))] = l;
        }
      }
      if (l == 0) {
        l = static_cast<std::int32_t>(parent_.size());
        parent_.push_back(l);
        size_.push_back(0);
      }
      lab[x] = l;
      ++size_[static_cast<std::size_t>(l)];
    }
  }
  // Sizes onto the roots (a root is its set's smallest label, so it comes first), then which
  // labels lie in a small region.
  const std::size_t n = parent_.size();
  for (std::size_t i = 1; i < n; ++i) {
    const std::int32_t root = find(static_cast<std::int32_t>(i));
    parent_[i] = root;
    if (root != static_cast<std::int32_t>(i)) size_[static_cast<std::size_t>(root)] += size_[i];
  }
  small_.resize(n);
  small_[0] = 0;
  for (std::size_t i = 1; i < n; ++i) small_[i] = size_[static_cast<std::size_t>(parent_[i])] <= max_size ? 1 : 0;
  for (int y = 0; y < h; ++y) {
    std::int16_t* row = image.ptr<std::int16_t>(y);
    const std::int32_t* lab = labels_.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      if (small_[static_cast<std::size_t>(lab[x])] != 0) row[x] = static_cast<std::int16_t>(new_value);
    }
  }
}

void HoleInterpolator::SweepVertical(const cv::Mat& d, const cv::Mat& mask, bool downward, cv::Mat& sum,
                                     cv::Mat& count) {
  const int w = d.cols;
  const int s = downward ? 0 : 1;
  const auto limit = static_cast<float>(max_distance_);
  // Per direction (source column offset -1, 0, +1) the nearest valid disparity on the line
  // through each column of the current row and its distance in steps (kFar: none yet), two rows
  // swapped; everything in float, four columns at a time (OpenCV's universal intrinsics).
  constexpr float kFar = 1e9f;
  for (int j = 0; j < 3; ++j) {
    line_val_[s][j].assign(2 * static_cast<std::size_t>(w), 0.0f);
    line_dist_[s][j].assign(2 * static_cast<std::size_t>(w), kFar);
  }
  hole_[s].resize(static_cast<std::size_t>(w));
  float* __restrict hole = hole_[s].data();
  const cv::v_float32x4 zero = cv::v_setzero_f32(), one = cv::v_setall_f32(1.0f), far = cv::v_setall_f32(kFar),
                        lim = cv::v_setall_f32(limit);
  const cv::v_uint32x4 none = cv::v_setzero_u32();
  int cur = 0;
  for (int step = 0; step < d.rows; ++step) {
    const int y = downward ? step : d.rows - 1 - step;
    float* __restrict sum_row = sum.ptr<float>(y);
    float* __restrict count_row = count.ptr<float>(y);
    const float* __restrict row = d.ptr<float>(y);
    const std::uint8_t* __restrict m = mask.ptr<std::uint8_t>(y);
    int x = 0;
    for (; x + 4 <= w; x += 4) {
      // OpenCV's v_load_expand_q reads its four bytes as one int, undefined (and reported by
      // UBSan) where the mask row's address is not a multiple of 4: through an aligned local.
      alignas(4) std::uint8_t four[4];
      std::memcpy(four, m + x, sizeof four);
      const cv::v_float32x4 in_mask = cv::v_reinterpret_as_f32(cv::v_load_expand_q(four) != none);
      cv::v_store(hole + x, (cv::v_load(row + x) == zero) & in_mask);
    }
    for (; x < w; ++x) hole[x] = (row[x] == 0.0f && m[x] != 0) ? kAllBits : 0.0f;
    std::fill(sum_row, sum_row + w, 0.0f);
    std::fill(count_row, count_row + w, 0.0f);
    const int prev = 1 - cur;
    const float* __restrict src = step == 0 ? nullptr : d.ptr<float>(downward ? y - 1 : y + 1);
    for (int j = 0; j < 3; ++j) {
      const int dx = j - 1;
      float* __restrict val = line_val_[s][j].data() + static_cast<std::size_t>(cur) * w;
      const float* __restrict pval = line_val_[s][j].data() + static_cast<std::size_t>(prev) * w;
      float* __restrict dist = line_dist_[s][j].data() + static_cast<std::size_t>(cur) * w;
      const float* __restrict pdist = line_dist_[s][j].data() + static_cast<std::size_t>(prev) * w;
      if (src == nullptr) {
        std::fill(dist, dist + w, kFar);
        continue;
      }
      const int x0 = std::max(0, -dx);
      const int x1 = std::min(w, w - dx);
      if (x0 > 0) dist[0] = kFar;
      if (x1 < w) dist[w - 1] = kFar;
      x = x0;
      for (; x + 4 <= x1; x += 4) {
        const cv::v_float32x4 v = cv::v_load(src + x + dx);
        const cv::v_float32x4 valid = v > zero;
        const cv::v_float32x4 nv = cv::v_select(valid, v, cv::v_load(pval + x + dx));
        const cv::v_float32x4 nd = cv::v_select(valid, one, cv::v_min(cv::v_load(pdist + x + dx) + one, far));
        cv::v_store(val + x, nv);
        cv::v_store(dist + x, nd);
        const cv::v_float32x4 use = cv::v_load(hole + x) & (nd <= lim);
        cv::v_store(sum_row + x, cv::v_load(sum_row + x) + (use & nv));
        cv::v_store(count_row + x, cv::v_load(count_row + x) + (use & one));
      }
      for (; x < x1; ++x) {
        const float v = src[x + dx];
        const bool valid = v > 0.0f;
        val[x] = valid ? v : pval[x + dx];
        dist[x] = valid ? 1.0f : std::min(pdist[x + dx] + 1.0f, kFar);
        if (std::bit_cast<std::uint32_t>(hole[x]) != 0 && dist[x] <= limit) {
          sum_row[x] += val[x];
          count_row[x] += 1.0f;
        }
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
    count_[s].create(d.size(), CV_32FC1);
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
      float* __restrict row = d.ptr<float>(y);
      const std::uint8_t* __restrict m = mask.ptr<std::uint8_t>(y);
      float* __restrict s0 = sum_[0].ptr<float>(y);
      float* __restrict c0 = count_[0].ptr<float>(y);
      const float* __restrict s1 = sum_[1].ptr<float>(y);
      const float* __restrict c1 = count_[1].ptr<float>(y);
      // Branch-free: the nearest valid column to the left (its value) as the row is passed.
      int last = -limit - 1;
      float last_value = 0.0f;
      for (int x = 0; x < w; ++x) {
        const float v = row[x];
        const bool valid = v > 0.0f;
        last = valid ? x : last;
        last_value = valid ? v : last_value;
        const bool use = !valid && x - last <= limit;
        s0[x] = (s0[x] + s1[x]) + (use ? last_value : 0.0f);
        c0[x] = c0[x] + c1[x] + (use ? 1.0f : 0.0f);
      }
      // The nearest valid column to the right; holes are written as they are passed (a filled
      // value is never a source: `valid` looks at values > 0 not yet passed, all original).
      last = w + limit;
      last_value = 0.0f;
      for (int x = w - 1; x >= 0; --x) {
        const float v = row[x];
        const bool valid = v > 0.0f;
        last = valid ? x : last;
        last_value = valid ? v : last_value;
        const bool use = !valid && last - x <= limit;
        const float sum = s0[x] + (use ? last_value : 0.0f);
        const float count = c0[x] + (use ? 1.0f : 0.0f);
        const bool fill = !valid && m[x] != 0 && count > 0.0f;
        row[x] = fill ? sum / count : v;
        n += fill ? 1 : 0;
      }
    }
    filled += n;
  });
  return filled.load();
}

}  // namespace rsoi::stereo
