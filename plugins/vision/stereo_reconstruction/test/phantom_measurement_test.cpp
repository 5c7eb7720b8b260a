// Measurement (reported, loosely bounded): the simulated phantom at 1280 x 768 against the
// camera's ground-truth depth, before and after the hole interpolation. Writes
// phantom_reconstruction.csv and phantom_disparity.png / phantom_depth_error.png here.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

// The phantom footprint's corners (phantom frame, z = 0) in the default left camera's image.
std::vector<cv::Point> FootprintInImage(const msg::CameraInfo& info) {
  const Eigen::Vector3d eye(0.07, -0.34, 0.5), target(0.07, 0.06, 0.015), up(0, 0, 1);
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);
  std::vector<cv::Point> out;
  for (const auto& c : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.14, 0, 0), Eigen::Vector3d(0.14, 0.12, 0),
                        Eigen::Vector3d(0, 0.12, 0)}) {
    const Eigen::Vector3d p = c - eye;
    const double u = info.p[0] * x.dot(p) / z.dot(p) + info.p[2];
    const double v = info.p[5] * y.dot(p) / z.dot(p) + info.p[6];
    out.emplace_back(cvRound(u), cvRound(v));
  }
  return out;
}

struct Score {
  double coverage = 0, rms_mm = 0, max_mm = 0;
  std::size_t points = 0;
};

Score Compare(const msg::PointCloud& cloud, const float* depth, int width, int roi_pixels) {
  Score s;
  double sq = 0;
  const auto& p = *cloud.data;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const float gt = depth[static_cast<std::size_t>(p.row[k]) * static_cast<std::size_t>(width) +
                           static_cast<std::size_t>(p.col[k])];
    const double e = static_cast<double>(p.xyz[k].z()) - gt;
    sq += e * e;
    s.max_mm = std::max(s.max_mm, std::abs(e) * 1e3);
  }
  s.points = p.size();
  s.coverage = static_cast<double>(p.size()) / roi_pixels;
  s.rms_mm = p.size() > 0 ? std::sqrt(sq / static_cast<double>(p.size())) * 1e3 : 0.0;
  return s;
}

TEST(PhantomMeasurement, ReconstructionAt1280x768AgainstGroundTruthDepth) {
  testing::DeploymentHarness h({RSOI_PLUGIN_DIR}, testing::CurrentTestName());
  // The ROI is found from the camera model first (a short run publishes the CameraInfo).
  json m = testing::DeploymentHarness::Manifest(0.02);
  const json cam = {{"phantom", std::string(RSOI_PHANTOM_DIR) + "/prostate.json"}, {"seed", 3}};
  m["instances"] = {{{"id", "cam"}, {"plugin", "stereo_camera_sim"}, {"config", cam}}};
  msg::CameraInfo info;
  {
    auto& d = h.Create(m);
    auto& tap = h.Tap(d, "cam", "camera_info");
    ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
    info = testing::Drain<msg::CameraInfo>(tap).at(0);
  }
  const auto roi = FootprintInImage(info);
  json roi_json = json::array();
  for (const auto& p : roi) roi_json.push_back({p.x, p.y});
  m["instances"].push_back(
      {{"id", "raw"}, {"plugin", "stereo_reconstruction"}, {"config", {{"roi", roi_json}, {"interpolate", false}}}});
  m["instances"].push_back({{"id", "recon"}, {"plugin", "stereo_reconstruction"}, {"config", {{"roi", roi_json}}}});
  m["connections"] = {{{"from", "cam.stereo"}, {"to", "raw.stereo"}},
                      {{"from", "cam.camera_info"}, {"to", "raw.camera_info"}},
                      {{"from", "cam.stereo"}, {"to", "recon.stereo"}},
                      {{"from", "cam.camera_info"}, {"to", "recon.camera_info"}}};
  auto& d = h.Create(m);
  auto& raw_tap = h.Tap(d, "raw", "cloud");
  auto& cloud_tap = h.Tap(d, "recon", "cloud");
  auto& disp_tap = h.Tap(d, "recon", "disparity");
  auto& depth_tap = h.Tap(d, "cam", "depth");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto raw = testing::Drain<msg::PointCloud>(raw_tap).at(0);
  const auto cloud = testing::Drain<msg::PointCloud>(cloud_tap).at(0);
  const auto disparity = testing::Drain<msg::Image>(disp_tap).at(0);
  const auto depth = testing::Drain<msg::Image>(depth_tap).at(0);
  const int w = static_cast<int>(depth.width), hgt = static_cast<int>(depth.height);
  ASSERT_EQ(w, 1280);
  ASSERT_EQ(hgt, 768);
  cv::Mat mask(hgt, w, CV_8UC1, cv::Scalar(0));
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{roi}, cv::Scalar(255));
  const int roi_pixels = cv::countNonZero(mask);
  const auto* gt = reinterpret_cast<const float*>(depth.data->data());
  const Score before = Compare(raw, gt, w, roi_pixels);
  const Score after = Compare(cloud, gt, w, roi_pixels);

  std::ofstream csv(std::string(RSOI_TEST_OUTPUT_DIR) + "/phantom_reconstruction.csv");
  csv << "stage,roi_pixels,points,coverage,rms_depth_error_mm,max_depth_error_mm\n"
      << "before_interpolation," << roi_pixels << "," << before.points << "," << before.coverage << "," << before.rms_mm
      << "," << before.max_mm << "\n"
      << "after_interpolation," << roi_pixels << "," << after.points << "," << after.coverage << "," << after.rms_mm
      << "," << after.max_mm << "\n";
  std::printf(
      "phantom 1280x768, ROI %d px: before interpolation %zu points (%.2f %%), RMS %.2f mm, max %.1f mm;\n"
      "                         after  interpolation %zu points (%.2f %%), RMS %.2f mm, max %.1f mm\n",
      roi_pixels, before.points, 100 * before.coverage, before.rms_mm, before.max_mm, after.points,
      100 * after.coverage, after.rms_mm, after.max_mm);

  // Pictures: the disparity (ROI outlined) and |depth error| (0..5 mm) over the ROI.
  const cv::Mat dmat(hgt, w, CV_32FC1, const_cast<std::uint8_t*>(disparity.data->data()));
  cv::Mat u8, colour;
  dmat.convertTo(u8, CV_8U, 255.0 / 210.0);
  cv::applyColorMap(u8, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar(0, 0, 0), dmat <= 0.0f);
  cv::polylines(colour, std::vector<std::vector<cv::Point>>{roi}, true, cv::Scalar(255, 255, 255), 2);
  cv::imwrite(std::string(RSOI_TEST_OUTPUT_DIR) + "/phantom_disparity.png", colour);
  cv::Mat err(hgt, w, CV_8UC1, cv::Scalar(0));
  const auto& p = *cloud.data;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const float g = gt[static_cast<std::size_t>(p.row[k]) * 1280u + static_cast<std::size_t>(p.col[k])];
    err.at<std::uint8_t>(p.row[k], p.col[k]) =
        cv::saturate_cast<std::uint8_t>(std::abs(p.xyz[k].z() - g) * 1e3 / 5.0 * 255.0);
  }
  cv::applyColorMap(err, colour, cv::COLORMAP_INFERNO);
  cv::imwrite(std::string(RSOI_TEST_OUTPUT_DIR) + "/phantom_depth_error.png", colour(cv::boundingRect(roi)));

  EXPECT_GE(after.coverage, before.coverage);
  EXPECT_GT(after.coverage, 0.9);
  EXPECT_LT(after.rms_mm, 10.0) << "loose: a 1 px disparity error is ~3.5 mm at 0.6 m";
}

}  // namespace
}  // namespace rsoi
