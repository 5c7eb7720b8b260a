// The calibration tool on real images: Debian opencv-doc's chessboard stereo set (9x6 inner
// corners). Writes calibration_chessboard.json and calibration_chessboard.csv into the build tree.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rsoi/stereo/calibration.hpp"

namespace rsoi::stereo {
namespace {

namespace fs = std::filesystem;
const fs::path kData = RSOI_OPENCV_DATA_DIR;
const fs::path kOut = RSOI_TEST_OUTPUT_DIR;

TEST(StereoCalibrateTool, CalibratesTheOpenCvChessboardSetWithSubPixelRms) {
  if (!fs::exists(kData / "left01.jpg")) GTEST_SKIP() << kData << " has no left01.jpg (install opencv-doc)";
  const fs::path out = kOut / "calibration_chessboard.json";
  fs::remove(out);
  const std::string cmd = std::string(RSOI_CALIBRATE_TOOL) + " --dir " + kData.string() +
                          " --cols 9 --rows 6 --square 0.025 -o " + out.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const StereoCalibration c = LoadCalibration(out);
  std::cout << "chessboard: " << c.pairs_used << " pairs, RMS stereo " << c.rms_px << " px, left " << c.left_rms_px
            << " px, right " << c.right_rms_px << " px, baseline " << c.baseline_m << " m\n";
  std::ofstream(kOut / "calibration_chessboard.csv") << "pairs_used,rms_px,left_rms_px,right_rms_px,baseline_m\n"
                                                     << c.pairs_used << "," << c.rms_px << "," << c.left_rms_px << ","
                                                     << c.right_rms_px << "," << c.baseline_m << "\n";
  EXPECT_EQ(c.image_size, cv::Size(640, 480));
  EXPECT_GE(c.pairs_used, 10) << "13 pairs ship (no 10); the board is visible in nearly all";
  EXPECT_GT(c.rms_px, 0.0);
  EXPECT_LT(c.rms_px, 1.0);
  EXPECT_LT(c.left_rms_px, 1.0);
  EXPECT_LT(c.right_rms_px, 1.0);
  EXPECT_GT(c.baseline_m, 0.0);
  EXPECT_NEAR(-c.right.p(0, 3) / c.right.p(0, 0), c.baseline_m, 1e-6 * c.baseline_m + 1e-9);

  // Rectified, the corners of a pair lie on the same rows.
  const ChessboardOptions board{{9, 6}, 0.025};
  const auto det = DetectChessboards({kData / "left03.jpg"}, {kData / "right03.jpg"}, board);
  ASSERT_EQ(det.left.size(), 1u);
  std::vector<cv::Point2f> l, r;
  cv::undistortPoints(det.left[0], l, c.left.k, c.left.d, c.left.r, c.left.p);
  cv::undistortPoints(det.right[0], r, c.right.k, c.right.d, c.right.r, c.right.p);
  double worst = 0.0;
  for (std::size_t i = 0; i < l.size(); ++i) {
    worst = std::max(worst, static_cast<double>(std::abs(l[i].y - r[i].y)));
    EXPECT_GT(l[i].x - r[i].x, 0.0f) << "positive disparity";
  }
  std::cout << "rectified row difference, pair 03: max " << worst << " px\n";
  EXPECT_LT(worst, 1.0);
}

TEST(StereoCalibrateTool, FailsWithAMessageOnMissingImages) {
  const std::string cmd = std::string(RSOI_CALIBRATE_TOOL) + " --left nothing_here.jpg --right nothing.jpg -o " +
                          (kOut / "never.json").string() + " 2> " + (kOut / "calibrate_error.txt").string();
  EXPECT_NE(std::system(cmd.c_str()), 0);
  std::ifstream in(kOut / "calibrate_error.txt");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("nothing_here.jpg: cannot read the image"), std::string::npos) << text;
}

TEST(LoadCalibration, NamesTheFileAndPointerOfABadValue) {
  const fs::path f = kOut / "bad_calibration.json";
  std::ofstream(f) << R"({"image_size": [640, 480], "left": {"k": [1, 2, 3]}})";
  try {
    (void)LoadCalibration(f);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), f.string() + ": /left/k: expected an array of 9 numbers, got [1,2,3]");
  }
}

}  // namespace
}  // namespace rsoi::stereo
