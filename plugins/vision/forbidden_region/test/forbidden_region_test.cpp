// forbidden_region in a deployment: stereo_camera_sim's ground-truth depth -> depth_to_cloud ->
// forbidden_region; the region must lie on the phantom's surface (so the camera pose derived from
// the camera's eye/target/phantom_origin is right) and inside the rectangle the polygon was drawn from.
#include <gtest/gtest.h>

#include "frvf_scene.hpp"
#include "harness.hpp"
#include "region.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

const std::string kPhantom = std::string(RSOI_PHANTOM_DIR) + "/prostate.json";

class ForbiddenRegionTest : public ::testing::Test {
 protected:
  json Manifest(const json& region_config) const {
    json cam = scene_.CameraConfig();
    cam["phantom"] = kPhantom;
    cam["seed"] = 5;
    json m = testing::DeploymentHarness::Manifest(0.05);
    m["instances"] = {{{"id", "cam"}, {"plugin", "stereo_camera_sim"}, {"config", cam}},
                      {{"id", "d2c"}, {"plugin", "depth_to_cloud"}},
                      {{"id", "fr"}, {"plugin", "forbidden_region"}, {"config", region_config}}};
    m["connections"] = {{{"from", "cam.depth"}, {"to", "d2c.depth"}},
                        {{"from", "cam.camera_info"}, {"to", "d2c.camera_info"}},
                        {{"from", "cam.stereo"}, {"to", "d2c.stereo"}},
                        {{"from", "d2c.cloud"}, {"to", "fr.cloud"}}};
    return m;
  }
  json RegionConfig() const {
    const json poly = scene_.Polygon(phantom_, 0.01, 0.05, -0.02, 0.02);
    return {{"roi", scene_.Roi(poly)}, {"polygon", poly}, {"camera_pose", scene_.CameraPose()}};
  }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
  testing::FrvfScene scene_;
  const phantom::Phantom phantom_ = phantom::Phantom::Load(kPhantom);
};

TEST_F(ForbiddenRegionTest, TheRegionLiesOnThePhantomInsideTheDrawnRectangleInTheRobotFrame) {
  auto& d = h_.Create(Manifest(RegionConfig()));
  auto& tap = h_.Tap(d, "fr", "region");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto regions = testing::Drain<msg::PointCloud>(tap);
  ASSERT_EQ(regions.size(), 1u) << "update: once publishes one region";
  const auto& pts = *regions[0].data;
  EXPECT_EQ(regions[0].header.frame_id, "slave");
  ASSERT_GT(pts.size(), 150u);
  ASSERT_EQ(pts.rgb.size(), pts.size());
  double worst_height = 0.0;
  for (const auto& p : pts.xyz) {
    const Eigen::Vector3d local = p.cast<double>() - scene_.origin;
    worst_height = std::max(worst_height, std::abs(local.z() - phantom_.Height(local.x(), local.y())));
    EXPECT_GT(p.x(), 0.01 - 0.002);
    EXPECT_LT(p.x(), 0.05 + 0.002);
    EXPECT_GT(p.y(), -0.02 - 0.002);
    EXPECT_LT(p.y(), 0.02 + 0.002);
  }
  EXPECT_LT(worst_height, 2e-4) << "points off the phantom: the camera pose is wrong";
}

TEST_F(ForbiddenRegionTest, EveryCloudModePublishesOneRegionPerCloud) {
  json cfg = RegionConfig();
  cfg["update"] = "every_cloud";
  json m = Manifest(cfg);
  m["duration"] = 0.1;  // frames at 0, 1/30, 2/30, 3/30
  auto& d = h_.Create(m);
  auto& tap = h_.Tap(d, "fr", "region");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(testing::Drain<msg::PointCloud>(tap).size(), 3u);
}

TEST_F(ForbiddenRegionTest, APolygonVertexOutsideTheRoiIsAConfigError) {
  json cfg = RegionConfig();
  cfg["polygon"][1] = {500.0, 10.0};
  auto& d = h_.Create(Manifest(cfg));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  EXPECT_NE(
      d.FindInstance("fr")->stats().last_error.find(
          "/instances/2/config/polygon: expected every vertex inside the region of interest, got vertex 1 [500, 10] "
          "outside it"),
      std::string::npos)
      << d.FindInstance("fr")->stats().last_error;
}

TEST_F(ForbiddenRegionTest, ACameraPoseOfBothFormsIsAConfigError) {
  json cfg = RegionConfig();
  cfg["camera_pose"]["translation"] = {0, 0, 0};
  auto& d = h_.Create(Manifest(cfg));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  EXPECT_NE(d.FindInstance("fr")->stats().last_error.find(
                "/instances/2/config/camera_pose: expected either {translation, rotation_wxyz} or {eye, target[, up, "
                "phantom_origin_m]}, got keys of both forms"),
            std::string::npos)
      << d.FindInstance("fr")->stats().last_error;
}

TEST(ForbiddenRegionGeometry, LookAtMatchesTheSimulatedCamera) {
  const testing::FrvfScene scene;
  const Eigen::Isometry3d mine = forbidden_region::LookAt(scene.eye, scene.target, scene.up);
  EXPECT_TRUE(mine.isApprox(scene.Left().pose, 1e-12));
  const Eigen::Isometry3d robot =
      forbidden_region::CameraInRobotFromLookAt(scene.eye, scene.target, scene.up, scene.origin);
  EXPECT_TRUE(robot.translation().isApprox(scene.eye + scene.origin, 1e-12));
}

TEST(ForbiddenRegionGeometry, PolygonContainsItsInsideAndBoundaryOnly) {
  const forbidden_region::ImagePolygon tri({{0, 0}, {10, 0}, {0, 10}});
  EXPECT_TRUE(tri.Contains(2, 2));
  EXPECT_TRUE(tri.Contains(5, 0));
  EXPECT_FALSE(tri.Contains(6, 6));
}

}  // namespace
}  // namespace rsoi
