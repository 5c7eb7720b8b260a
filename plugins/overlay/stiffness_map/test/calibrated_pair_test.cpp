// The overlay on a real calibration, where K != P: opencv-doc's chessboard pair, calibrated by
// rsoi-stereo-calibrate, rectified, played by stereo_files with that calibration's CameraInfo.
// A chessboard corner triangulated from the rectified pair is palpated; the overlay's circle must
// centre on that corner's pixel in the rectified images within 1 px (it projects with P after R).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/msg/camera_model.hpp"
#include "rsoi/stereo/calibration.hpp"

namespace rsoi {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kData = RSOI_OPENCV_DATA_DIR;
const cv::Size kBoard(9, 6);

cv::Mat View(const msg::Image& im) {
  return cv::Mat(static_cast<int>(im.height), static_cast<int>(im.width), CV_8UC3,
                 const_cast<std::uint8_t*>(im.data->data()), im.stride);
}

// Centroid of the pixels where `a` and `b` differ, and how many there are.
std::pair<Eigen::Vector2d, int> Changed(const cv::Mat& a, const cv::Mat& b) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      if (a.at<cv::Vec3b>(y, x) != b.at<cv::Vec3b>(y, x)) {
        sum += Eigen::Vector2d(x, y);
        ++n;
      }
    }
  }
  return {n > 0 ? Eigen::Vector2d(sum / n) : Eigen::Vector2d::Zero(), n};
}

std::vector<cv::Point2f> Corners(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(grey, kBoard, corners)) return {};
  cv::cornerSubPix(grey, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  return corners;
}

class CalibratedPair : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kData / "left03.jpg")) GTEST_SKIP() << kData << " has no left03.jpg (install opencv-doc)";
    out_ = fs::path(RSOI_TEST_OUTPUT_DIR) / "calibrated_pair";
    fs::create_directories(out_);
    const fs::path file = out_ / "calibration.json";
    const std::string cmd = std::string(RSOI_CALIBRATE_TOOL) + " --dir " + kData.string() +
                            " --cols 9 --rows 6 --square 0.025 -o " + file.string() + " > " +
                            (out_ / "calibrate.log").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    calibration_file_ = file;
    cal_ = stereo::LoadCalibration(file);
  }

  fs::path out_;
  fs::path calibration_file_;
  stereo::StereoCalibration cal_;
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_SCRIPT_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(CalibratedPair, TheSdkModelRectifiesRawCornersAsOpenCvDoes) {
  const msg::PinholeCameraModel left(cal_.LeftCameraInfo());
  const cv::Mat raw = cv::imread((kData / "left03.jpg").string(), cv::IMREAD_COLOR);
  const auto corners = Corners(raw);
  ASSERT_EQ(corners.size(), 54u);
  std::vector<cv::Point2f> expected;
  cv::undistortPoints(corners, expected, cal_.left.k, cal_.left.d, cal_.left.r, cal_.left.p);
  double worst = 0.0, worst_back = 0.0;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector2d raw_uv(corners[i].x, corners[i].y);
    const Eigen::Vector2d rect = left.RectifyPoint(raw_uv);
    worst = std::max(worst, (rect - Eigen::Vector2d(expected[i].x, expected[i].y)).norm());
    worst_back = std::max(worst_back, (left.UnrectifyPoint(rect) - raw_uv).norm());
  }
  std::cout << "rectified corners: max " << worst << " px from cv::undistortPoints, unrectified back within "
            << worst_back << " px\n";
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(worst_back, 0.01);
}

TEST_F(CalibratedPair, TheOverlayCircleOfATriangulatedCornerLandsOnItInTheRectifiedImages) {
  const msg::CameraInfo info = cal_.LeftCameraInfo();
  const msg::StereoCameraModel model(info, cal_.RightCameraInfo());
  const double k_vs_p = std::hypot(info.k[2] - info.p[2], info.k[5] - info.p[6]);
  std::cout << "K: fx " << info.k[0] << " cx " << info.k[2] << " cy " << info.k[5] << "; P: fx " << info.p[0] << " cx "
            << info.p[2] << " cy " << info.p[6] << "; baseline " << model.baseline() << " m\n";
  ASSERT_GT(k_vs_p, 5.0) << "this calibration must tell K from P";

  // The rectified pair (what stereo_files plays; the overlay draws on rectified video).
  const cv::Size size = cal_.image_size;
  cv::Mat rect[2];
  const stereo::CameraModel* cams[2] = {&cal_.left, &cal_.right};
  for (int i = 0; i < 2; ++i) {
    const cv::Mat raw = cv::imread((kData / (i == 0 ? "left03.jpg" : "right03.jpg")).string(), cv::IMREAD_COLOR);
    ASSERT_EQ(raw.size(), size);
    cv::Mat mx, my;
    cv::initUndistortRectifyMap(cams[i]->k, cams[i]->d, cams[i]->r, cams[i]->p, size, CV_32FC1, mx, my);
    cv::remap(raw, rect[i], mx, my, cv::INTER_LINEAR);
    ASSERT_TRUE(cv::imwrite((out_ / (i == 0 ? "left_rect.png" : "right_rect.png")).string(), rect[i]));
  }
  const auto l = Corners(rect[0]);
  const auto r = Corners(rect[1]);
  ASSERT_EQ(l.size(), 54u);
  ASSERT_EQ(r.size(), 54u);
  // The corner nearest the image centre, triangulated into the left camera frame.
  const cv::Point2f centre(static_cast<float>(size.width) / 2.0f, static_cast<float>(size.height) / 2.0f);
  std::size_t best = 0;
  for (std::size_t i = 0; i < l.size(); ++i) {
    if (cv::norm(l[i] - centre) < cv::norm(l[best] - centre)) best = i;
  }
  const Eigen::Vector2d left_px(l[best].x, l[best].y), right_px(r[best].x, r[best].y);
  const auto point = model.TriangulateToCamera(left_px, right_px);
  ASSERT_TRUE(point);
  const Eigen::Vector3d k_uv = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(info.k.data()) * *point;
  std::cout << "corner " << best << " at (" << left_px.transpose() << ") / (" << right_px.transpose() << ") px, "
            << point->transpose() << " m in the left camera frame; K would draw it "
            << (k_uv.head<2>() / k_uv.z() - left_px).norm() << " px away\n";

  json m = testing::DeploymentHarness::Manifest(0.3);
  m["instances"] = {
      {{"id", "pair"},
       {"plugin", "stereo_files"},
       {"config",
        {{"left", (out_ / "left_rect.png").string()},
         {"right", (out_ / "right_rect.png").string()},
         {"calibration", calibration_file_.string()}}}},
      {{"id", "script"},
       {"plugin", "test_palpation_script"},
       {"config",
        {{"palpations", {{{"at", {point->x(), point->y(), point->z()}}, {"k", 9500}, {"from_s", 0.0}, {"to_s", 0.1}}}},
         {"camera_translation", {0, 0, 0}},
         {"camera_rotation_xyzw", {0, 0, 0, 1}}}}},
      {{"id", "overlay"}, {"plugin", "stiffness_map"}, {"config", {{"colour_bar", false}, {"disc_radius_m", 0.006}}}}};
  m["connections"] = {{{"from", "script.estimate"}, {"to", "overlay.estimate"}, {"policy", "queue"}, {"depth", 128}},
                      {{"from", "pair.stereo"}, {"to", "overlay.stereo"}},
                      {{"from", "pair.camera_info"}, {"to", "overlay.camera_info"}},
                      {{"from", "script.camera_to_robot"}, {"to", "overlay.camera_to_robot"}}};
  auto& d = h_.Create(m);
  auto& stereo_tap = h_.Tap(d, "pair", "stereo");
  auto& left_tap = h_.Tap(d, "overlay", "overlay_left");
  auto& right_tap = h_.Tap(d, "overlay", "overlay_right");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  std::map<std::uint64_t, msg::StereoImage> stereo;
  for (auto& s : testing::Drain<msg::StereoImage>(stereo_tap)) stereo[s.header.seq] = s;
  const auto lefts = testing::Drain<msg::Image>(left_tap);
  const auto rights = testing::Drain<msg::Image>(right_tap);
  ASSERT_FALSE(lefts.empty());
  ASSERT_FALSE(rights.empty());
  const msg::Image& overlay_left = lefts.back();
  const msg::Image& overlay_right = rights.back();
  ASSERT_TRUE(stereo.count(overlay_left.header.seq));
  ASSERT_EQ(overlay_right.header.seq, overlay_left.header.seq);
  const msg::StereoImage& video = stereo.at(overlay_left.header.seq);
  cv::Mat bgr;
  cv::cvtColor(View(overlay_left), bgr, cv::COLOR_RGB2BGR);
  cv::imwrite((out_ / "overlay_left.png").string(), bgr);

  const auto [left_centre, left_n] = Changed(View(video.left), View(overlay_left));
  const auto [right_centre, right_n] = Changed(View(video.right), View(overlay_right));
  std::cout << "circle centres: left (" << left_centre.transpose() << ") over " << left_n << " px, "
            << (left_centre - left_px).norm() << " px from the corner; right (" << right_centre.transpose() << ") over "
            << right_n << " px, " << (right_centre - right_px).norm() << " px from the corner\n";
  ASSERT_GT(left_n, 100);
  ASSERT_GT(right_n, 100);
  EXPECT_LT((left_centre - left_px).norm(), 1.0);
  EXPECT_LT((right_centre - right_px).norm(), 1.0);
}

}  // namespace
}  // namespace rsoi
