#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"
#include "tool_detector.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

// The camera simulator's default look-at pose (its README), in the phantom frame.
Eigen::Isometry3d DefaultCameraPose(const Eigen::Vector3d& phantom_origin) {
  const Eigen::Vector3d eye(0.07, -0.34, 0.5);
  const Eigen::Vector3d target(0.07, 0.06, 0.015);
  const Eigen::Vector3d f = (target - eye).normalized();
  const Eigen::Vector3d x = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = f.cross(x);
  pose.linear().col(2) = f;
  pose.translation() = eye + phantom_origin;
  return pose;
}

class ToolRegistrationTest : public ::testing::Test {
 protected:
  struct Out {
    std::vector<msg::Transform> camera;
    std::vector<msg::Transform> local;
  };
  Out Run(const json& waypoints, double duration, const json& palpations, const Eigen::Vector3d& origin,
          int width = 640) {
    json m = testing::DeploymentHarness::Manifest(duration);
    m["instances"] = {
        {{"id", "camera"},
         {"plugin", "stereo_camera_sim"},
         {"config",
          {{"width", width}, {"height", width * 3 / 5}, {"phantom_origin_m", {origin.x(), origin.y(), origin.z()}}}}},
        {{"id", "script"},
         {"plugin", "test_palpation_script"},
         {"config",
          {{"palpations", palpations},
           {"waypoints", waypoints},
           {"hold_s", 0.2},
           {"camera_translation", {0, 0, 0}},
           {"camera_rotation_xyzw", {0, 0, 0, 1}}}}},
        {{"id", "reg"}, {"plugin", "tool_registration"}, {"config", json::object()}}};
    m["connections"] = {{{"from", "script.tool_pose"}, {"to", "camera.tool_pose"}},
                        {{"from", "script.tool_pose"}, {"to", "reg.tool_pose"}},
                        {{"from", "script.contact"}, {"to", "reg.contact"}, {"policy", "queue"}, {"depth", 64}},
                        {{"from", "camera.stereo"}, {"to", "reg.stereo"}},
                        {{"from", "camera.camera_info"}, {"to", "reg.camera_info"}}};
    auto& d = h_.Create(m);
    auto& c = h_.Tap(d, "reg", "camera_to_robot");
    auto& l = h_.Tap(d, "reg", "local_to_robot");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    return {testing::Drain<msg::Transform>(c), testing::Drain<msg::Transform>(l)};
  }
  // A 3 x 3 x 2 grid of tool positions above the phantom (phantom frame, shifted by origin).
  static json Grid(const Eigen::Vector3d& origin) {
    json w = json::array();
    for (double z : {0.05, 0.08}) {
      for (double y : {0.03, 0.06, 0.09}) {
        for (double x : {0.02, 0.07, 0.12}) {
          w.push_back(x + origin.x());
          w.push_back(y + origin.y());
          w.push_back(z + origin.z());
        }
      }
    }
    return w;
  }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR, RSOI_SCRIPT_PLUGIN_DIR},
                                testing::CurrentTestName()};
};

TEST_F(ToolRegistrationTest, RecoversTheCameraPoseFromTheTipSeenInTheStereoPair) {
  const Eigen::Vector3d origin(-0.07, -0.06, -0.04);
  const Out out = Run(Grid(origin), 18 * 0.2 + 0.1, json::array(), origin);
  ASSERT_FALSE(out.camera.empty()) << "no registration";
  const Eigen::Isometry3d truth = DefaultCameraPose(origin);
  const Eigen::Isometry3d est = out.camera.back().ToIsometry();
  EXPECT_EQ(out.camera.back().header.frame_id, "robot");
  EXPECT_EQ(out.camera.back().child_frame_id, "camera_left");
  const double angle = Eigen::AngleAxisd(truth.rotation().transpose() * est.rotation()).angle();
  // The tip's image centroid is good to a few tenths of a pixel at 640 px (f = 493 px, Z ~ 0.6 m:
  // ~0.7 mm in depth per 0.1 px of disparity); over an 0.1 m spread that is a few mrad.
  EXPECT_LT(angle, 0.01) << "rotation error " << angle << " rad";
  EXPECT_LT((est.translation() - truth.translation()).norm(), 0.004);
  // A point on the tissue maps to within 2 mm (the dissertation's registration accuracy).
  const Eigen::Vector3d on_tissue = origin + Eigen::Vector3d(0.105, 0.06, 0.03);
  EXPECT_LT((est.inverse() * on_tissue - truth.inverse() * on_tissue).norm(), 0.002);
  std::ifstream report(h_.output_dir() + "/registration.json");
  ASSERT_TRUE(report.good());
  const json r = json::parse(report);
  EXPECT_GE(r.at("samples").get<int>(), 8);
  EXPECT_LT(r.at("rms_m").get<double>(), 0.002);
  std::printf("registration: %d samples, rms %.3f mm, rotation error %.3f mrad, translation error %.3f mm\n",
              r.at("samples").get<int>(), r.at("rms_m").get<double>() * 1000, angle * 1000,
              (est.translation() - truth.translation()).norm() * 1000);
}

TEST_F(ToolRegistrationTest, TheLocalFrameComesFromTheFirstThreeDistinctContacts) {
  json p = json::array();
  // The second contact is a bounce on the first point: skipped.
  const std::vector<Eigen::Vector3d> at = {
      {0.01, 0.02, 0.0}, {0.0102, 0.0201, 0.0}, {0.11, 0.02, 0.0}, {0.01, 0.1, 0.0}, {0.05, 0.05, 0.0}};
  for (std::size_t i = 0; i < at.size(); ++i) {
    p.push_back({{"at", {at[i].x(), at[i].y(), at[i].z()}},
                 {"k", 5000},
                 {"from_s", 0.01 + 0.1 * static_cast<double>(i)},
                 {"to_s", 0.06 + 0.1 * static_cast<double>(i)}});
  }
  const Out out = Run(json::array(), 0.6, p, Eigen::Vector3d::Zero(), 160);
  EXPECT_TRUE(out.camera.empty());  // no tool positions: no camera registration
  ASSERT_FALSE(out.local.empty());
  const Eigen::Isometry3d l = out.local.back().ToIsometry();
  EXPECT_TRUE(l.translation().isApprox(at[0]));
  EXPECT_TRUE(l.rotation().isApprox(Eigen::Matrix3d::Identity(), 1e-9));
  EXPECT_EQ(out.local.back().child_frame_id, "local");
}

TEST(ToolDetector, FindsAGreyDiscAndIgnoresColouredBackground) {
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(200, 140, 120));
  cv::circle(img, {70, 50}, 8, cv::Scalar(190, 190, 196), cv::FILLED);
  const auto b = tool_registration::DetectTool(img, {});
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->centroid.x(), 70, 0.05);
  EXPECT_NEAR(b->centroid.y(), 50, 0.05);
  // Half hidden (cut by a coloured band): not a whole sphere, refused.
  cv::rectangle(img, cv::Rect(60, 50, 30, 20), cv::Scalar(200, 140, 120), cv::FILLED);
  EXPECT_FALSE(tool_registration::DetectTool(img, {}));
}

}  // namespace
}  // namespace rsoi
