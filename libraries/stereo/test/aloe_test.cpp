// The Middlebury Aloe pair that Debian's opencv-doc ships (aloeL.jpg, aloeR.jpg, aloeGT.png):
// bad-pixel rate |d - d_gt| > 1 px and the share of invalid pixels, for the pipeline and for
// OpenCV's raw StereoBM and StereoSGBM on the same images. Writes aloe.csv and disparity PNGs.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rsoi/stereo/reconstruction.hpp"

namespace rsoi::stereo {
namespace {

namespace fs = std::filesystem;
const fs::path kData = RSOI_OPENCV_DATA_DIR;
const fs::path kOut = RSOI_TEST_OUTPUT_DIR;

struct Score {
  double bad = 0;        ///< share of GT pixels that are invalid or off by more than 1 px
  double invalid = 0;    ///< share of GT pixels without a disparity
  double bad_valid = 0;  ///< share of the matched GT pixels off by more than 1 px
};

// The ground truth: 8-bit, value = disparity in px at the images' full 1282 x 1110 size, 0 =
// unknown (see aloe_scale in aloe.csv: the median of gt / sgbm over confident pixels is 1.00).
Score Evaluate(const cv::Mat& d, const cv::Mat& gt) {
  long n = 0, bad = 0, invalid = 0;
  for (int y = 0; y < gt.rows; ++y) {
    for (int x = 0; x < gt.cols; ++x) {
      const int g = gt.at<std::uint8_t>(y, x);
      if (g == 0) continue;
      ++n;
      const float v = d.at<float>(y, x);
      if (!(v > 0.0f)) {
        ++invalid;
        ++bad;
      } else if (std::abs(v - static_cast<float>(g)) > 1.0f) {
        ++bad;
      }
    }
  }
  return {static_cast<double>(bad) / static_cast<double>(n), static_cast<double>(invalid) / static_cast<double>(n),
          static_cast<double>(bad - invalid) / static_cast<double>(std::max(1L, n - invalid))};
}

// OpenCV's fixed-point result (x16) to px, invalid (< min) as 0.
cv::Mat ToFloat(const cv::Mat& fixed_point, int min_disparity) {
  cv::Mat f;
  fixed_point.convertTo(f, CV_32F, 1.0 / 16.0);
  f.setTo(0.0f, f < static_cast<float>(min_disparity));
  return f;
}

void SavePng(const cv::Mat& d, const std::string& name) {
  cv::Mat u8, colour;
  d.convertTo(u8, CV_8U, 255.0 / 215.0);
  cv::applyColorMap(u8, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar(0, 0, 0), d <= 0.0f);
  cv::imwrite((kOut / name).string(), colour);
}

class Aloe : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kData / "aloeGT.png")) GTEST_SKIP() << kData << " has no aloeGT.png (install opencv-doc)";
    left_ = cv::imread((kData / "aloeL.jpg").string(), cv::IMREAD_COLOR);
    right_ = cv::imread((kData / "aloeR.jpg").string(), cv::IMREAD_COLOR);
    gt_ = cv::imread((kData / "aloeGT.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(gt_.type(), CV_8UC1);
    ASSERT_EQ(left_.size(), gt_.size()) << "the jpgs are the full-size pair of the ground truth";
    cv::cvtColor(left_, left_, cv::COLOR_BGR2RGB);
    cv::cvtColor(right_, right_, cv::COLOR_BGR2RGB);
    cv::cvtColor(left_, gray_left_, cv::COLOR_RGB2GRAY);
    cv::cvtColor(right_, gray_right_, cv::COLOR_RGB2GRAY);
  }
  cv::Mat left_, right_, gray_left_, gray_right_, gt_;
};

TEST_F(Aloe, PipelineBeatsRawBlockMatchingAndReachesRawSemiGlobal) {
  const int min_d = 1, max_d = 200, n = NumDisparities(min_d, max_d);

  // OpenCV's raw block matcher: defaults but the dissertation's 13 x 13 window and our range.
  auto bm = cv::StereoBM::create(n, 13);
  bm->setMinDisparity(min_d);
  cv::Mat fp;
  bm->compute(gray_left_, gray_right_, fp);
  const cv::Mat raw_bm = ToFloat(fp, min_d);
  // OpenCV's raw semi-global matcher as its stereo_match sample sets it up (3 x 3 window,
  // P1 = 8 * 3^2, P2 = 32 * 3^2, ...), same range.
  auto sgbm = cv::StereoSGBM::create(min_d, n, 3, 8 * 9, 32 * 9, 1, 63, 10, 100, 32, cv::StereoSGBM::MODE_SGBM);
  sgbm->compute(gray_left_, gray_right_, fp);
  const cv::Mat raw_sgbm = ToFloat(fp, min_d);

  // The scale of the ground truth: median of gt / d over pixels both have.
  std::vector<double> ratio;
  for (int y = 0; y < gt_.rows; ++y) {
    for (int x = 0; x < gt_.cols; ++x) {
      const float v = raw_sgbm.at<float>(y, x);
      if (v > 1.0f && gt_.at<std::uint8_t>(y, x) > 0) ratio.push_back(gt_.at<std::uint8_t>(y, x) / v);
    }
  }
  std::nth_element(ratio.begin(), ratio.begin() + static_cast<long>(ratio.size() / 2), ratio.end());
  const double scale = ratio[ratio.size() / 2];
  EXPECT_NEAR(scale, 1.0, 0.02) << "the ground truth is in pixels of these images";

  // The pipeline as the plugin runs it with its defaults, the ROI being the whole image.
  ReconstructionOptions o;
  Reconstruction rec(o);
  msg::CameraInfo info;
  info.p = {1000, 0, 641, 0, 0, 1000, 555, 0, 0, 0, 1, 0};
  info.baseline_m = 0.16;
  cv::Mat pipeline, no_interp;
  msg::PointCloudData cloud;
  const FrameStats stats = rec.Process(left_, right_, RectifiedCamera::FromCameraInfo(info), pipeline, cloud);
  ReconstructionOptions raw_o = o;
  raw_o.interpolate = false;
  Reconstruction(raw_o).Process(left_, right_, RectifiedCamera::FromCameraInfo(info), no_interp, cloud);
  ReconstructionOptions border = o;
  border.matcher.full_width = false;
  cv::Mat pipeline_border;
  Reconstruction(border).Process(left_, right_, RectifiedCamera::FromCameraInfo(info), pipeline_border, cloud);
  ReconstructionOptions halved = o;
  halved.matcher.half_resolution_margin = true;
  cv::Mat pipeline_halved;
  Reconstruction(halved).Process(left_, right_, RectifiedCamera::FromCameraInfo(info), pipeline_halved, cloud);
  ReconstructionOptions unique = o;
  unique.matcher.uniqueness_ratio = 10;
  cv::Mat pipeline_unique;
  Reconstruction(unique).Process(left_, right_, RectifiedCamera::FromCameraInfo(info), pipeline_unique, cloud);
  ReconstructionOptions sg = o;
  sg.matcher.kind = MatcherKind::kSemiGlobal;
  cv::Mat pipeline_sgbm;
  Reconstruction(sg).Process(left_, right_, RectifiedCamera::FromCameraInfo(info), pipeline_sgbm, cloud);

  const Score s_bm = Evaluate(raw_bm, gt_), s_sgbm = Evaluate(raw_sgbm, gt_), s_pipe = Evaluate(pipeline, gt_),
              s_noint = Evaluate(no_interp, gt_), s_psg = Evaluate(pipeline_sgbm, gt_),
              s_border = Evaluate(pipeline_border, gt_), s_halved = Evaluate(pipeline_halved, gt_),
              s_unique = Evaluate(pipeline_unique, gt_);
  std::ofstream csv(kOut / "aloe.csv");
  csv << "method,bad_rate,invalid_share,bad_rate_of_matched,aloe_scale\n";
  const auto row = [&](const char* name, const Score& s) {
    csv << name << "," << s.bad << "," << s.invalid << "," << s.bad_valid << "," << scale << "\n";
    std::printf("%-38s bad %5.2f %%  invalid %5.1f %%  bad among matched %5.1f %%\n", name, 100 * s.bad,
                100 * s.invalid, 100 * s.bad_valid);
  };
  row("opencv_stereobm_raw", s_bm);
  row("opencv_stereosgbm_raw", s_sgbm);
  row("pipeline_bm_no_interpolation", s_noint);
  row("pipeline_bm", s_pipe);
  row("pipeline_sgbm", s_psg);
  row("pipeline_bm_without_full_width", s_border);
  row("pipeline_bm_margin_half_resolution", s_halved);
  row("pipeline_bm_uniqueness_ratio_10", s_unique);
  std::printf("ground-truth scale %.3f; pipeline filled %d of %d pixels\n", scale, stats.interpolated,
              stats.roi_pixels);
  SavePng(raw_bm, "aloe_opencv_bm.png");
  SavePng(raw_sgbm, "aloe_opencv_sgbm.png");
  SavePng(no_interp, "aloe_pipeline_no_interpolation.png");
  SavePng(pipeline, "aloe_pipeline.png");
  SavePng(pipeline_sgbm, "aloe_pipeline_sgbm.png");
  cv::Mat gtf;
  gt_.convertTo(gtf, CV_32F);
  SavePng(gtf, "aloe_ground_truth.png");

  EXPECT_LT(s_pipe.bad, s_bm.bad) << "the default pipeline beats OpenCV's raw block matcher";
  EXPECT_LE(s_pipe.bad, s_sgbm.bad) << "the default pipeline reaches OpenCV's raw semi-global matcher";
  EXPECT_LE(s_psg.bad, s_sgbm.bad) << "and so does its semi-global option";
  EXPECT_LT(s_border.bad, s_bm.bad) << "without the full-width matching it still beats raw BM";
  EXPECT_LT(s_pipe.invalid, s_noint.invalid) << "the interpolation fills holes";
  // The pipeline's defaults before the uniqueness check was dropped (uniqueness ratio 10, the
  // margin partly at half resolution) scored 21.51 %; the left-right check rejects what the
  // uniqueness check did, and more right matches survive without it.
  EXPECT_LT(s_pipe.bad, 0.2151) << "no worse than the pipeline with its former defaults";
  EXPECT_LE(s_pipe.bad, s_unique.bad) << "the uniqueness check costs more right matches than wrong ones";
  EXPECT_LE(s_halved.bad, s_pipe.bad + 0.005) << "the margin partly at half resolution costs at most half a point";
  RecordProperty("pipeline_bm_bad_rate", std::to_string(s_pipe.bad));
  RecordProperty("raw_sgbm_bad_rate", std::to_string(s_sgbm.bad));
}

}  // namespace
}  // namespace rsoi::stereo
