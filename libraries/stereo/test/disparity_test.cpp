// Unit tests of the matcher wrapper, the hole interpolation and the reprojection.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "rsoi/stereo/disparity.hpp"
#include "rsoi/stereo/reconstruction.hpp"

namespace rsoi::stereo {
namespace {

// A random texture and its copy shifted by `shift` px: the right image of a fronto-parallel
// plane at disparity `shift`.
std::pair<cv::Mat, cv::Mat> ShiftedPair(cv::Size size, int shift, std::uint64_t seed = 7) {
  cv::RNG rng(seed);
  cv::Mat small(size.height / 2 + 1, (size.width + shift) / 2 + 1, CV_8UC1);
  rng.fill(small, cv::RNG::UNIFORM, 0, 256);
  cv::Mat big;
  cv::resize(small, big, {}, 2.0, 2.0, cv::INTER_LINEAR);
  cv::Mat left = big(cv::Rect(0, 0, size.width, size.height)).clone();  // left(x) = right(x - shift)
  cv::Mat right = big(cv::Rect(shift, 0, size.width, size.height)).clone();
  return {left, right};
}

TEST(NumDisparities, RoundsTheRangeUpToAMultipleOf16) {
  EXPECT_EQ(NumDisparities(1, 200), 208);
  EXPECT_EQ(NumDisparities(1, 16), 16);
  EXPECT_EQ(NumDisparities(1, 17), 32);
  EXPECT_EQ(NumDisparities(10, 25), 16);
}

TEST(CheckOptions, NamesTheBadOption) {
  MatcherOptions o;
  o.block_size = 12;
  EXPECT_THROW(
      {
        try {
          CheckOptions(o);
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(), "block_size: expected an odd number in [5, 255], got 12");
          throw;
        }
      },
      std::invalid_argument);
  o = {};
  o.min_disparity = 0;
  EXPECT_THROW(CheckOptions(o), std::invalid_argument);
  o = {};
  o.max_disparity = 0;
  EXPECT_THROW(CheckOptions(o), std::invalid_argument);
}

class MatcherTest : public ::testing::TestWithParam<MatcherKind> {};

TEST_P(MatcherTest, RecoversTheShiftOfATexturedPlaneAndDiscardsOutOfRange) {
  MatcherOptions o;
  o.kind = GetParam();
  o.min_disparity = 1;
  o.max_disparity = 40;
  DisparityMatcher m(o);
  const auto [left, right] = ShiftedPair({320, 120}, 23);
  cv::Mat d;
  m.Compute(left, right, d);
  ASSERT_EQ(d.type(), CV_32FC1);
  int valid = 0;
  double worst = 0.0;
  for (int y = 10; y < d.rows - 10; ++y) {
    for (int x = 60; x < d.cols - 10; ++x) {
      const float v = d.at<float>(y, x);
      if (v > 0.0f) {
        ++valid;
        worst = std::max(worst, std::abs(v - 23.0));
      }
    }
  }
  EXPECT_GT(valid, 0.95 * (d.rows - 20) * (d.cols - 70));
  EXPECT_LT(worst, 0.5);
  // The same pair with a range that ends below the true shift: nothing may be reported above it.
  o.max_disparity = 20;  // 20 values round up to 32: OpenCV searches [1, 32], 21..32 are dropped
  DisparityMatcher narrow(o);
  narrow.Compute(left, right, d);
  double top = 0.0;
  cv::minMaxLoc(d, nullptr, &top);
  EXPECT_LE(top, 20.0);
}

TEST_P(MatcherTest, FullWidthMatchesTheLeftColumnsOverTheDisparitiesThatFit) {
  MatcherOptions o;
  o.kind = GetParam();
  o.max_disparity = 40;  // OpenCV alone leaves x < 1 + 48 unmatched
  const auto [left, right] = ShiftedPair({320, 120}, 23);
  cv::Mat full, opencv_border;
  DisparityMatcher(o).Compute(left, right, full);
  o.full_width = false;
  DisparityMatcher(o).Compute(left, right, opencv_border);
  int matched_full = 0, matched_border = 0;
  for (int y = 10; y < 110; ++y) {
    for (int x = 0; x < 49; ++x) {
      const float v = full.at<float>(y, x);
      EXPECT_LE(v, static_cast<float>(x)) << "a match inside the right image only";
      // Left of x = 23 the true match lies outside the right image (no right answer exists).
      if (v > 0.0f && x >= 23 + 7) {
        ++matched_full;
        EXPECT_NEAR(v, 23.0f, 0.5f) << x << "," << y;
      }
      matched_border += opencv_border.at<float>(y, x) > 0.0f ? 1 : 0;
    }
  }
  EXPECT_EQ(matched_border, 0);
  EXPECT_GT(matched_full, 95 * (49 - 30)) << "columns x >= 23 + half a window are matched";
}

INSTANTIATE_TEST_SUITE_P(BothMatchers, MatcherTest,
                         ::testing::Values(MatcherKind::kBlockMatching, MatcherKind::kSemiGlobal));

// The block matcher runs in row bands of its own (one StereoBM per sub-band, each one stripe
// of OpenCV's, with its context rows): every disparity must be the one a single StereoBM gives
// on the whole image, on either parity of the row count, with and without the left-right check,
// and with the speckle filter on one thread (one band) as cv::filterSpeckles on the whole. With
// the whole margin at full resolution that is StereoBM on the padded images everywhere; with the
// margin matched on its own (the default), StereoBM on the images padded by the margin's last
// columns only, from where it matches (the margin's own test follows).
TEST(DisparityMatcher, TheBandedBlockMatcherGivesWholeImageStereoBMsDisparities) {
  for (const int rows : {501, 500}) {
    // Disparity growing down the image (10 .. 45 px) and a flat, textureless patch.
    const cv::Size size(420, rows);
    auto [left, right] = ShiftedPair(cv::Size(size.width + 64, rows), 0, 11);
    for (int y = 0; y < rows; ++y) {
      const int shift = 10 + 35 * y / rows;
      left(cv::Rect(shift, y, size.width, 1)).copyTo(right(cv::Rect(0, y, size.width, 1)));
    }
    left = left(cv::Rect(cv::Point(), size)).clone();
    right = right(cv::Rect(cv::Point(), size)).clone();
    left(cv::Rect(200, 100, 60, 60)).setTo(128);
    for (const bool own_margin : {false, true}) {
      for (const int lr : {1, -1}) {
        for (const int speckle : {0, 50}) {
          // A speckle region may cross the margin's edge: compared where the margin is padded only.
          if (own_margin && speckle > 0) continue;
          MatcherOptions o;
          o.min_disparity = 1;
          o.max_disparity = 60;
          o.lowpass_sigma = 0.0;
          o.disp12_max_diff = lr;
          o.speckle_window = speckle;
          o.half_resolution_margin = own_margin;
          const int threads = cv::getNumThreads();
          if (speckle > 0) cv::setNumThreads(1);
          DisparityMatcher m(o);
          cv::Mat banded;
          m.Compute(left, right, banded);
          cv::setNumThreads(threads);

          const int n = NumDisparities(o.min_disparity, o.max_disparity);
          // With its own margin, the images are padded by the margin's last columns only, and the
          // parts matched on their own end where that StereoBM begins.
          const int seam = o.margin_full_resolution_right;
          const int pad = own_margin ? seam : o.min_disparity + n;
          const int first = own_margin ? o.min_disparity + n - 1 + o.block_size / 2 - seam : 0;
          auto bm = cv::StereoBM::create(n, o.block_size);
          bm->setMinDisparity(o.min_disparity);
          bm->setUniquenessRatio(o.uniqueness_ratio);
          bm->setDisp12MaxDiff(lr);
          cv::Mat pl, pr, fp;
          cv::copyMakeBorder(left, pl, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
          cv::copyMakeBorder(right, pr, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
          bm->compute(pl, pr, fp);
          if (speckle > 0) cv::filterSpeckles(fp, 0, speckle, o.speckle_range * 16);
          int valid = 0, differing = 0;
          for (int y = 0; y < rows; ++y) {
            for (int x = first; x < size.width; ++x) {
              const int v = fp.at<std::int16_t>(y, x + pad);
              const float want = (v < 16 * o.min_disparity || v > 16 * o.max_disparity || v > 16 * x)
                                     ? 0.0f
                                     : static_cast<float>(v) / 16.0f;
              differing += banded.at<float>(y, x) != want ? 1 : 0;
              valid += want > 0.0f ? 1 : 0;
            }
          }
          EXPECT_EQ(differing, 0) << rows << " rows, lr " << lr << ", speckle " << speckle << ", own margin "
                                  << own_margin;
          EXPECT_GT(valid, rows * (size.width - first) / 2) << "most pixels are matched";
        }
      }
    }
  }
}

// The margin matched on its own: its first 96 columns at full resolution, its last 22 (next to
// the matched region) at full resolution too, the columns between at half resolution, whose
// disparities come in 2 x 2 blocks, doubled.
TEST(DisparityMatcher, TheMarginIsMatchedAtFullAndHalfResolution) {
  const int shift = 60;
  const auto [left, right] = ShiftedPair({480, 200}, shift, 5);
  MatcherOptions o;
  o.speckle_window = 0;  // the half-resolution blocks as they come
  o.half_resolution_margin = true;
  ASSERT_EQ(o.margin_full_resolution_left, 96);
  ASSERT_EQ(o.margin_full_resolution_right, 22);
  DisparityMatcher m(o);
  cv::Mat d;
  m.Compute(left, right, d);
  const int margin = o.min_disparity + NumDisparities(o.min_disparity, o.max_disparity) - 1 + o.block_size / 2;
  ASSERT_EQ(margin, 214);
  const auto halved = [&](int x) { return x >= 96 && x < margin - 22; };
  int matched_full = 0, matched_half = 0, off = 0, unblocked = 0;
  for (int y = 10; y < 190; ++y) {
    for (int x = 0; x < margin + 20; ++x) {
      const float v = d.at<float>(y, x);
      EXPECT_LE(v, static_cast<float>(x)) << "a match inside the right image only";
      if (v <= 0.0f) continue;
      if (x >= shift + 7) {
        (halved(x) ? matched_half : matched_full) += 1;
        off += std::abs(v - static_cast<float>(shift)) > (halved(x) ? 1.0f : 0.5f) ? 1 : 0;
      }
      // Half resolution: the 2 x 2 block of (y, x) holds one value (the one before the range check).
      if (halved(x) && halved(x + 1) && x % 2 == 0 && y % 2 == 0) {
        const float b = d.at<float>(y, x + 1), c = d.at<float>(y + 1, x), e = d.at<float>(y + 1, x + 1);
        unblocked += (b != v || c != v || e != v) ? 1 : 0;
      }
    }
  }
  EXPECT_GT(matched_full, 0.9 * 180 * (96 - shift - 7 + 22 + 20));
  EXPECT_GT(matched_half, 0.9 * 180 * (margin - 22 - 96));
  EXPECT_LT(off, (matched_full + matched_half) / 100) << "the true shift, to 1 px at half resolution";
  EXPECT_EQ(unblocked, 0);
  // The whole margin at half resolution: every column from 0.
  o.margin_full_resolution_left = 0;
  o.margin_full_resolution_right = 0;
  DisparityMatcher half(o);
  half.Compute(left, right, d);
  int matched = 0, blocks = 0;
  for (int y = 10; y < 190; ++y) {
    for (int x = shift + 8; x < margin; ++x) {
      const float v = d.at<float>(y, x);
      matched += v > 0.0f && std::abs(v - static_cast<float>(shift)) <= 1.0f ? 1 : 0;
      blocks += x % 2 == 0 && y % 2 == 0 && v == d.at<float>(y + 1, x + 1) ? 1 : 0;
    }
  }
  EXPECT_GT(matched, 0.9 * 180 * (margin - shift - 8));
  EXPECT_GT(blocks, 0.9 * 90 * (margin - shift - 8) / 2);
}

// The union-find speckle filter against OpenCV's flood fill, on disparities with regions of
// every size: smooth ramps (neighbours within the range), steps beyond it, noise, none.
TEST(SpeckleFilter, EqualsCvFilterSpeckles) {
  cv::RNG rng(9);
  for (const int rows : {1, 2, 57, 300}) {
    cv::Mat d(rows, 211, CV_16SC1);
    for (int y = 0; y < d.rows; ++y) {
      for (int x = 0; x < d.cols; ++x) {
        const double u = rng.uniform(0.0, 1.0);
        const int ramp = 16 * (20 + (x + 2 * y) / 7) + rng.uniform(-8, 9);
        d.at<std::int16_t>(y, x) = static_cast<std::int16_t>(u < 0.15   ? 0
                                                             : u < 0.3  ? rng.uniform(16, 3200)
                                                             : u < 0.35 ? -16
                                                                        : ramp);
      }
    }
    cv::rectangle(d, {40, 5, 30, 20}, cv::Scalar(800), cv::FILLED);  // a plateau, size 600
    for (const int max_size : {0, 5, 100, 600, 10000}) {
      for (const int max_diff : {0, 16, 32}) {
        cv::Mat want = d.clone(), got = d.clone();
        cv::filterSpeckles(want, 0, max_size, max_diff);
        SpeckleFilter().Apply(got, 0, max_size, max_diff);
        EXPECT_EQ(cv::countNonZero(want != got), 0) << rows << " rows, size " << max_size << ", diff " << max_diff;
      }
    }
  }
}

TEST(HoleInterpolator, AveragesTheNearestValidPixelInEachOfEightDirections) {
  cv::Mat d(41, 41, CV_32FC1, cv::Scalar(0));
  const cv::Mat mask(d.size(), CV_8UC1, cv::Scalar(255));
  // Around the centre (20, 20): left at 5 px, right at 3 px, up at 20 px, down-right diagonal at 2.
  d.at<float>(20, 15) = 10.0f;
  d.at<float>(20, 23) = 20.0f;
  d.at<float>(0, 20) = 30.0f;
  d.at<float>(22, 22) = 60.0f;
  HoleInterpolator interp(20);
  cv::Mat a = d.clone();
  EXPECT_GT(interp.Fill(a, mask), 0);
  EXPECT_FLOAT_EQ(a.at<float>(20, 20), (10.0f + 20.0f + 30.0f + 60.0f) / 4.0f);
  EXPECT_FLOAT_EQ(a.at<float>(20, 15), 10.0f) << "valid pixels are kept";
  EXPECT_FLOAT_EQ(a.at<float>(21, 20), 0.0f) << "the top source is 21 px above, and no other lies on its 8 lines";
}

// Against the definition, pixel by pixel: each hole inside the mask walks the 8 directions up to
// the limit and takes the mean of the first original disparity met on each.
TEST(HoleInterpolator, EqualsTheDirectEightDirectionSearch) {
  cv::RNG rng(3);
  for (const int limit : {20, 3}) {
    cv::Mat d(97, 131, CV_32FC1, cv::Scalar(0));
    for (int y = 0; y < d.rows; ++y) {
      for (int x = 0; x < d.cols; ++x) {
        // Sparse sources with runs of holes of every length, and a band with none.
        if (rng.uniform(0.0, 1.0) < (y > 40 && y < 70 ? 0.02 : 0.4)) d.at<float>(y, x) = rng.uniform(1.0f, 200.0f);
      }
    }
    cv::Mat mask(d.size(), CV_8UC1, cv::Scalar(0));
    cv::circle(mask, {65, 48}, 45, cv::Scalar(255), cv::FILLED);
    cv::Mat want = d.clone();
    int want_filled = 0;
    for (int y = 0; y < d.rows; ++y) {
      for (int x = 0; x < d.cols; ++x) {
        if (d.at<float>(y, x) > 0.0f || mask.at<std::uint8_t>(y, x) == 0) continue;
        float sum = 0.0f;
        int count = 0;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dy == 0) continue;
            for (int k = 1; k <= limit; ++k) {
              const int u = x + k * dx, v = y + k * dy;
              if (u < 0 || v < 0 || u >= d.cols || v >= d.rows) break;
              if (d.at<float>(v, u) > 0.0f) {
                sum += d.at<float>(v, u);
                ++count;
                break;
              }
            }
          }
        }
        if (count > 0) {
          want.at<float>(y, x) = sum / static_cast<float>(count);
          ++want_filled;
        }
      }
    }
    cv::Mat got = d.clone();
    EXPECT_EQ(HoleInterpolator(limit).Fill(got, mask), want_filled);
    int differing = 0;
    for (int y = 0; y < d.rows; ++y) {
      for (int x = 0; x < d.cols; ++x) {
        const float a = got.at<float>(y, x), b = want.at<float>(y, x);
        differing += std::abs(a - b) > 1e-4f * b ? 1 : 0;
      }
    }
    EXPECT_EQ(differing, 0) << "limit " << limit;
    EXPECT_GT(want_filled, 1000);
  }
}

TEST(HoleInterpolator, LeavesPixelsOutsideTheMaskAndFarFromDataAlone) {
  cv::Mat d(60, 60, CV_32FC1, cv::Scalar(0));
  d.at<float>(5, 5) = 7.0f;
  cv::Mat mask(d.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 30, 60)).setTo(255);
  HoleInterpolator interp(20);
  interp.Fill(d, mask);
  EXPECT_FLOAT_EQ(d.at<float>(5, 25), 7.0f) << "20 px to the right, inside the mask";
  EXPECT_FLOAT_EQ(d.at<float>(5, 26), 0.0f) << "21 px: too far";
  EXPECT_FLOAT_EQ(d.at<float>(25, 25), 7.0f) << "on the diagonal, 20 steps";
  EXPECT_FLOAT_EQ(d.at<float>(6, 7), 0.0f) << "on no line through the source";
  EXPECT_FLOAT_EQ(d.at<float>(5, 35), 0.0f) << "outside the mask";
  EXPECT_FLOAT_EQ(d.at<float>(59, 59), 0.0f);
}

TEST(HoleInterpolator, FilledValuesDoNotFeedOtherHoles) {
  cv::Mat d(1, 50, CV_32FC1, cv::Scalar(0));
  d.at<float>(0, 0) = 4.0f;
  const cv::Mat mask(d.size(), CV_8UC1, cv::Scalar(255));
  HoleInterpolator(5).Fill(d, mask);
  EXPECT_FLOAT_EQ(d.at<float>(0, 5), 4.0f);
  EXPECT_FLOAT_EQ(d.at<float>(0, 6), 0.0f);
}

TEST(Reconstruction, ReprojectsAPlaneToItsDepthWithColourRowAndColumn) {
  const int shift = 24;
  auto [gl, gr] = ShiftedPair({320, 160}, shift);
  cv::Mat left, right;
  cv::cvtColor(gl, left, cv::COLOR_GRAY2RGB);
  cv::cvtColor(gr, right, cv::COLOR_GRAY2RGB);
  ReconstructionOptions o;
  o.matcher.max_disparity = 48;
  o.roi = {{100, 40}, {300, 40}, {300, 140}, {100, 140}};
  Reconstruction rec(o);
  msg::CameraInfo info;
  info.p = {400, 0, 160, 0, 0, 400, 80, 0, 0, 0, 1, 0};
  info.baseline_m = 0.1;
  const auto cam = RectifiedCamera::FromCameraInfo(info);
  cv::Mat disparity;
  msg::PointCloudData cloud;
  const FrameStats s = rec.Process(left, right, cam, disparity, cloud);
  EXPECT_GT(s.roi_pixels, 200 * 100);
  ASSERT_GT(cloud.size(), 0.95 * s.roi_pixels);
  ASSERT_EQ(cloud.rgb.size(), cloud.size());
  ASSERT_EQ(cloud.row.size(), cloud.size());
  ASSERT_EQ(cloud.col.size(), cloud.size());
  const double z = 400 * 0.1 / shift;
  for (std::size_t k = 0; k < cloud.size(); k += 97) {
    const auto& p = cloud.xyz[k];
    EXPECT_NEAR(p.z(), z, 0.02 * z);
    EXPECT_NEAR(p.x(), p.z() * (cloud.col[k] - 160.0) / 400.0, 1e-4);
    EXPECT_NEAR(p.y(), p.z() * (cloud.row[k] - 80.0) / 400.0, 1e-4);
    EXPECT_GE(cloud.col[k], 100);
    EXPECT_LE(cloud.col[k], 300);
    EXPECT_EQ(cloud.rgb[k][0], gl.at<std::uint8_t>(cloud.row[k], cloud.col[k]));
  }
  EXPECT_THROW(rec.Process(left, right(cv::Rect(0, 0, 100, 100)), cam, disparity, cloud), std::invalid_argument);
}

}  // namespace
}  // namespace rsoi::stereo
