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
#include "rsoi/stereo/reconstruction.hpp"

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

// An unrectified pair through Reconstruction with the calibration: the chessboard's points in
// the cloud (left camera frame) lie on the board plane that cv::solvePnP finds from the corners.
TEST(Reconstruction, RectifiesWithTheCalibrationAndReturnsPointsInTheLeftCameraFrame) {
  if (!fs::exists(kData / "left01.jpg")) GTEST_SKIP() << kData << " has no left01.jpg (install opencv-doc)";
  const ChessboardOptions board{{9, 6}, 0.025};
  std::vector<fs::path> left, right;
  for (const char* n : {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"}) {
    left.push_back(kData / (std::string("left") + n + ".jpg"));
    right.push_back(kData / (std::string("right") + n + ".jpg"));
  }
  const StereoCalibration cal = CalibrateStereo(DetectChessboards(left, right, board), board);
  const cv::Mat l = cv::imread((kData / "left03.jpg").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat r = cv::imread((kData / "right03.jpg").string(), cv::IMREAD_GRAYSCALE);
  ReconstructionOptions o;
  o.matcher.block_size = 9;  // the board at ~0.34 m is at d ~ 130 px: the default range [1, 200]
  Reconstruction rec(o, cal);
  cv::Mat disparity;
  msg::PointCloudData cloud;
  (void)rec.Process(l, r, RectifiedCamera::FromCalibration(cal), disparity, cloud);
  ASSERT_GT(cloud.size(), 1000u);

  const auto det = DetectChessboards({kData / "left03.jpg"}, {kData / "right03.jpg"}, board);
  std::vector<cv::Point3f> object;
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 9; ++x) object.emplace_back(static_cast<float>(x * 0.025), static_cast<float>(y * 0.025), 0.0f);
  }
  cv::Vec3d rvec, tvec;
  ASSERT_TRUE(cv::solvePnP(object, det.left[0], cal.left.k, cal.left.d, rvec, tvec));
  cv::Matx33d rot;
  cv::Rodrigues(rvec, rot);
  const cv::Vec3d normal = rot * cv::Vec3d(0, 0, 1);
  const double offset = normal.dot(tvec);
  // The board's inner region in the rectified left image.
  std::vector<cv::Point2f> rectified;
  cv::undistortPoints(det.left[0], rectified, cal.left.k, cal.left.d, cal.left.r, cal.left.p);
  const cv::Rect inner = cv::boundingRect(rectified);
  std::vector<double> distance;
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    if (!inner.contains(cv::Point(cloud.col[k], cloud.row[k]))) continue;
    const cv::Vec3d p(cloud.xyz[k].x(), cloud.xyz[k].y(), cloud.xyz[k].z());
    distance.push_back(std::abs(normal.dot(p) - offset));
  }
  ASSERT_GT(distance.size(), 500u);
  std::nth_element(distance.begin(), distance.begin() + static_cast<long>(distance.size() / 2), distance.end());
  const double median = distance[distance.size() / 2];
  std::cout << distance.size() << " board points, median distance to the solvePnP plane " << median * 1e3
            << " mm (board at " << cv::norm(tvec) << " m)\n";
  EXPECT_LT(median, 0.01 * cv::norm(tvec)) << "within 1 % of the distance";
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

// Found by the calibration fuzz target (tests/fuzz/corpus/calibration/regress_*): an image size
// beyond an int was cast regardless (undefined behaviour), and an optional figure that was not
// a number escaped as nlohmann's type_error, without the file.
TEST(LoadCalibration, RefusesSizesBeyondRangeAndOptionalFiguresThatAreNotNumbers) {
  const std::string good = R"("left": {"k": [800,0,320,0,800,240,0,0,1], "r": [1,0,0,0,1,0,0,0,1],
      "p": [800,0,320,0,0,800,240,0,0,0,1,0], "d": []},
    "right": {"k": [800,0,320,0,800,240,0,0,1], "r": [1,0,0,0,1,0,0,0,1],
      "p": [800,0,320,-4,0,800,240,0,0,0,1,0], "d": []},
    "rotation": [1,0,0,0,1,0,0,0,1], "translation_m": [-0.005,0,0], "baseline_m": 0.005)";
  const fs::path f = kOut / "bad_figures.json";
  auto message = [&](const std::string& text) {
    std::ofstream(f) << text;
    try {
      (void)LoadCalibration(f);
      return std::string("no error");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(message(R"({"image_size": [1e300, 480], )" + good + "}"),
            f.string() + ": /image_size/0: expected a whole number from 2 to 100000, got 1e+300");
  EXPECT_EQ(message(R"({"image_size": [640, 480.5], )" + good + "}"),
            f.string() + ": /image_size/1: expected a whole number from 2 to 100000, got 480.5");
  EXPECT_EQ(message(R"({"image_size": [640, 480], "rms_px": "low", )" + good + "}"),
            f.string() + ": /rms_px: expected a number, got \"low\"");
  EXPECT_EQ(message(R"({"image_size": [640, 480], "pairs_used": 1e30, )" + good + "}"),
            f.string() + ": /pairs_used: expected a whole number from 0 to 1000000, got 1e+30");
  EXPECT_EQ(message(R"({"image_size": [640, 480], "pairs_used": 12, )" + good + "}"), "no error");
}

}  // namespace
}  // namespace rsoi::stereo
