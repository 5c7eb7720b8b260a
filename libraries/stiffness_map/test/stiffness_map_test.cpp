#include "rsoi/stiffness_map/stiffness_map.hpp"

#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace {

using namespace rsoi::stiffness_map;

TEST(HslMapping, HueRunsGreenYellowRedOverTheRange) {
  EXPECT_DOUBLE_EQ(HueDegrees(StiffnessFraction(5000, 5000, 9500)), 120.0);
  EXPECT_DOUBLE_EQ(HueDegrees(StiffnessFraction(7250, 5000, 9500)), 60.0);
  EXPECT_DOUBLE_EQ(HueDegrees(StiffnessFraction(9500, 5000, 9500)), 0.0);
  EXPECT_DOUBLE_EQ(HueDegrees(StiffnessFraction(20000, 5000, 9500)), 0.0);  // clamped
  EXPECT_DOUBLE_EQ(HueDegrees(StiffnessFraction(10, 5000, 9500)), 120.0);
  EXPECT_DOUBLE_EQ(StiffnessFraction(NAN, 5000, 9500), 0.0);
}

TEST(HslMapping, ColoursMatchHandComputedValues) {
  EXPECT_EQ(HslColour(120, 1.0), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(HslColour(60, 1.0), cv::Vec3b(255, 255, 0));
  EXPECT_EQ(HslColour(0, 1.0), cv::Vec3b(255, 0, 0));
  EXPECT_EQ(HslColour(77, 0.0), cv::Vec3b(128, 128, 128));  // 127.5 rounds to even 128
  // H = 100, S = 0.7, L = 0.5: C = 0.7, X = C (1 - |100/60 - 1|) = 0.2333, m = 0.15
  // -> (X + m, C + m, m) = (0.3833, 0.85, 0.15) -> (97.75, 216.75, 38.25).
  EXPECT_EQ(HslColour(100, 0.7), cv::Vec3b(98, 217, 38));
}

TEST(HslMapping, SigmaPutsHalfSaturationOnTheDiscRim) {
  const double sigma = SigmaForRadius(10.0);
  EXPECT_NEAR(std::exp(-100.0 / sigma), 0.5, 1e-12);
}

cv::Mat Video(int w, int h, cv::Vec3b c) { return cv::Mat(h, w, CV_8UC3, cv::Scalar(c[0], c[1], c[2])); }

TEST(Composite, OneCircleOnItsRimBlendsHalfSaturatedYellow) {
  Accumulator acc(120, 80, 1e-3);
  Style style;  // 5000 .. 9500, alpha 0.5
  acc.Add({50, 40, SigmaForRadius(10), 7250});
  Scratch scratch;
  cv::Mat out;
  const cv::Mat video = Video(120, 80, {10, 20, 30});
  Composite(video, acc, std::nullopt, style, scratch, out);
  // (60, 40): d = 10 px, h = 0.5; hue 60, S 0.5: C = 0.5, X = 0.5, m = 0.25 -> (0.75, 0.75, 0.25)
  // -> (191.25, 191.25, 63.75); 0.5 video + 0.5 colour = (100.625, 105.625, 46.875).
  EXPECT_EQ(out.at<cv::Vec3b>(40, 60), cv::Vec3b(101, 106, 47));
  // The centre: S = 1, pure yellow (255, 255, 0) -> (132.5, 137.5, 15) -> rounds to even.
  EXPECT_EQ(out.at<cv::Vec3b>(40, 50), cv::Vec3b(132, 138, 15));
}

TEST(Composite, OverlappingCirclesSumSaturationAndBlendHue) {
  Accumulator acc(120, 80, 1e-3);
  Style style;
  acc.Add({50, 40, SigmaForRadius(10), 5000});  // green
  acc.Add({70, 40, SigmaForRadius(10), 9500});  // red
  Scratch scratch;
  cv::Mat out;
  const cv::Mat video = Video(120, 80, {11, 21, 30});
  Composite(video, acc, std::nullopt, style, scratch, out);
  // Midway: h = 0.5 + 0.5 = 1 (summed), stiffness mean 7250 -> hue 60: (255, 255, 0)
  // -> 0.5 (11, 21, 30) + 0.5 (255, 255, 0) = (133, 138, 15).
  EXPECT_EQ(out.at<cv::Vec3b>(40, 60), cv::Vec3b(133, 138, 15));
  // Saturation clips at 1: the centre of the green circle has h = 1 + 0.5^4 and is pure green.
  EXPECT_EQ(out.at<cv::Vec3b>(40, 50)[2], 15);
}

TEST(Composite, PixelsOutsideEveryCircleAreExactlyTheCameraImage) {
  Accumulator acc(160, 100, 1e-3);
  Style style;
  style.cutoff = 0.05;
  acc.Add({40, 50, SigmaForRadius(8), 6000});
  acc.Add({52, 50, SigmaForRadius(8), 9000});
  const Splat live{120, 30, SigmaForRadius(8), 9400};
  cv::Mat video(100, 160, CV_8UC3);
  cv::randu(video, 0, 256);
  Scratch scratch;
  cv::Mat out;
  Composite(video, acc, live, style, scratch, out);
  int inside = 0;
  int outside = 0;
  for (int y = 0; y < 100; ++y) {
    for (int x = 0; x < 160; ++x) {
      double h = 0.0;
      for (const Splat& s : {Splat{40, 50, SigmaForRadius(8), 0}, Splat{52, 50, SigmaForRadius(8), 0}, live}) {
        const double e = std::exp(-((x - s.x) * (x - s.x) + (y - s.y) * (y - s.y)) / s.sigma);
        h += e >= 1e-3 ? e : 0.0;
      }
      if (h < 0.05 * (1 - 1e-6)) {
        ++outside;
        ASSERT_EQ(out.at<cv::Vec3b>(y, x), video.at<cv::Vec3b>(y, x)) << "at " << x << "," << y;
      } else if (h > 0.2) {
        ++inside;
        EXPECT_NE(out.at<cv::Vec3b>(y, x), video.at<cv::Vec3b>(y, x)) << "at " << x << "," << y;
      }
    }
  }
  EXPECT_GT(inside, 300);
  EXPECT_GT(outside, 10000);
}

TEST(Map, RendersWithAColourBar) {
  Accumulator acc(40, 30, 1e-3);
  acc.Add({20, 15, SigmaForRadius(5), 9500});
  const cv::Mat map = RenderMap(acc, Style{}, 4, "N/m^1.5");
  EXPECT_GT(map.cols, 160);
  EXPECT_GT(map.rows, 120);
  // The bar's top is red and its bottom green.
  const int bar_x = 160 + 20 + 5;
  const cv::Vec3b top = map.at<cv::Vec3b>(10 + 2, bar_x);
  const cv::Vec3b bottom = map.at<cv::Vec3b>(10 + 120 - 3, bar_x);
  EXPECT_EQ(top[0], 255);
  EXPECT_LT(top[1], 12);
  EXPECT_EQ(bottom[1], 255);
  EXPECT_LT(bottom[0], 12);
}

// A grid of samples, as a raster: the interpolant is each sample's value at its cell, linear
// between (a plane is reproduced exactly), and nothing outside the samples' hull.
TEST(InterpolateLinear, HonoursTheSamplesAndIsLinearBetweenThem) {
  std::vector<Sample> samples;
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 5; ++i) {
      const double x = 4.0 + 7.0 * i;
      const double y = 3.0 + 7.0 * j;
      samples.push_back({x, y, 1.0 + 0.02 * x - 0.01 * y});
    }
  }
  samples[7].stiffness = 5.0;  // one hard palpation at (18, 10)
  const cv::Mat m = InterpolateLinear(samples, 40, 30);
  ASSERT_EQ(m.type(), CV_32FC2);
  ASSERT_EQ(m.size(), cv::Size(40, 30));
  auto at = [&](int x, int y) { return m.at<cv::Vec2f>(y, x); };
  EXPECT_FLOAT_EQ(at(18, 10)[0], 5.0f);  // its own value, not a blend with its neighbours
  EXPECT_EQ(at(18, 10)[1], 1.0f);
  // Away from it, the plane the other samples lie on.
  for (const auto& [x, y] : {std::pair{32, 24}, std::pair{5, 22}, std::pair{30, 4}, std::pair{4, 3}}) {
    EXPECT_NEAR(at(x, y)[0], 1.0 + 0.02 * x - 0.01 * y, 1e-5) << x << ", " << y;
    EXPECT_EQ(at(x, y)[1], 1.0f);
  }
  // Along the edge to its right-hand neighbour (25, 10): linear, 3/7 of the way at x = 21.
  const double right = 1.0 + 0.02 * 25 - 0.01 * 10;
  EXPECT_NEAR(at(25, 10)[0], right, 1e-5);
  EXPECT_NEAR(at(21, 10)[0], 5.0 + (right - 5.0) * 3.0 / 7.0, 1e-5);
  // Outside the hull (x < 4, y < 3, x > 32, y > 24): nothing.
  for (const auto& [x, y] : {std::pair{2, 10}, std::pair{10, 1}, std::pair{35, 10}, std::pair{10, 27}}) {
    EXPECT_EQ(at(x, y)[1], 0.0f) << x << ", " << y;
    EXPECT_EQ(at(x, y)[0], 0.0f);
  }
}

TEST(InterpolateLinear, MergesCoincidentSamplesAndNeedsThreeDistinctOnes) {
  EXPECT_EQ(cv::countNonZero(InterpolateLinear({{1, 1, 2.0}, {8, 1, 2.0}}, 10, 10).reshape(1)), 0);
  EXPECT_EQ(cv::countNonZero(InterpolateLinear({{1, 1, 2.0}, {5, 5, 2.0}, {9, 9, 2.0}}, 10, 10).reshape(1)), 0)
      << "collinear";
  const cv::Mat m = InterpolateLinear({{1, 1, 2.0}, {1, 1, 4.0}, {8, 1, 3.0}, {1, 8, 3.0}}, 10, 10);
  EXPECT_FLOAT_EQ(m.at<cv::Vec2f>(1, 1)[0], 3.0f);  // the mean of the two at (1, 1)
  EXPECT_FLOAT_EQ(m.at<cv::Vec2f>(4, 4)[0], 3.0f);
  EXPECT_EQ(m.at<cv::Vec2f>(8, 8)[1], 0.0f);
  EXPECT_EQ(InterpolateLinear({}, 0, 0).total(), 0u);
}

}  // namespace
