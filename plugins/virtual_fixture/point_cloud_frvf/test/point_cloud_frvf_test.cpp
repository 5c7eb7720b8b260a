// point_cloud_frvf in a deployment: camera ground-truth depth -> depth_to_cloud ->
// forbidden_region -> point_cloud_frvf, with tools parked above and below the wall.
#include <gtest/gtest.h>

#include "frvf_scene.hpp"
#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

const std::string kPhantom = std::string(RSOI_PHANTOM_DIR) + "/prostate.json";

class PointCloudFrvfTest : public ::testing::Test {
 protected:
  // Two tools at (x, y) in the robot frame, `above_m` and `below_m` from the true surface.
  json Manifest(const json& frvf_config, double x, double y, double above_m, double below_m,
                double duration = 0.3) const {
    json cam = scene_.CameraConfig();
    cam["phantom"] = kPhantom;
    const json poly = scene_.Polygon(phantom_, 0.01, 0.05, -0.02, 0.02);
    const double surface = phantom_.Height(x - scene_.origin.x(), y - scene_.origin.y()) + scene_.origin.z();
    json m = testing::DeploymentHarness::Manifest(duration);
    m["instances"] = {
        {{"id", "cam"}, {"plugin", "stereo_camera_sim"}, {"config", cam}},
        {{"id", "d2c"}, {"plugin", "depth_to_cloud"}},
        {{"id", "fr"},
         {"plugin", "forbidden_region"},
         {"config", {{"roi", scene_.Roi(poly)}, {"polygon", poly}, {"camera_pose", scene_.CameraPose()}}}},
        {{"id", "above"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", {x, y, surface + above_m}}}}},
        {{"id", "below"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", {x, y, surface + below_m}}}}},
        {{"id", "vf_above"}, {"plugin", "point_cloud_frvf"}, {"config", frvf_config}},
        {{"id", "vf_below"}, {"plugin", "point_cloud_frvf"}, {"config", frvf_config}}};
    m["connections"] = {{{"from", "cam.depth"}, {"to", "d2c.depth"}},
                        {{"from", "cam.camera_info"}, {"to", "d2c.camera_info"}},
                        {{"from", "d2c.cloud"}, {"to", "fr.cloud"}},
                        {{"from", "fr.region"}, {"to", "vf_above.cloud"}},
                        {{"from", "fr.region"}, {"to", "vf_below.cloud"}},
                        {{"from", "above.measured_cp"}, {"to", "vf_above.tool_cp"}, {"max_age", 0.005}},
                        {{"from", "below.measured_cp"}, {"to", "vf_below.tool_cp"}, {"max_age", 0.005}}};
    return m;
  }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
  testing::FrvfScene scene_;
  const phantom::Phantom phantom_ = phantom::Phantom::Load(kPhantom);
};

TEST_F(PointCloudFrvfTest, PushesOutAlongTheSurfaceNormalOnlyBeyondTheWallAfterTheBuildLatency) {
  const double x = 0.03, y = 0.0;
  // Wall at surface + 10 mm: one tool 15 mm up (outside), one 5 mm up (5 mm beyond the wall).
  auto& d = h_.Create(Manifest({{"build_latency_s", 0.05}, {"leaf_m", 0.003}}, x, y, 0.015, 0.005));
  auto& fa = h_.Tap(d, "vf_above", "wrench");
  auto& fb = h_.Tap(d, "vf_below", "wrench");
  auto& cb = h_.Tap(d, "vf_below", "contact");
  auto& surf = h_.Tap(d, "vf_below", "surface");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto above = testing::Drain<msg::Wrench>(fa);
  const auto below = testing::Drain<msg::Wrench>(fb);
  const auto contact = testing::Drain<msg::ContactEvent>(cb);
  ASSERT_EQ(below.size(), 300u);
  for (const auto& w : above) EXPECT_EQ(w.force, Eigen::Vector3d::Zero());
  // The camera's first frame is at t = 0, but its group runs after the 1 kHz one, so the fixture
  // reads the region at t = 1 ms: no wall before 51 ms, the wall from then on.
  std::size_t first = 0;
  while (first < below.size() && below[first].force == Eigen::Vector3d::Zero()) ++first;
  ASSERT_EQ(first, 51u) << "the wall is used from the first tick 50 ms after the cloud was read";
  const auto surfaces = testing::Drain<msg::PointCloud>(surf);
  ASSERT_EQ(surfaces.size(), 1u);
  const auto& s = *surfaces[0].data;
  ASSERT_GT(s.size(), 20u);
  ASSERT_EQ(s.normals.size(), s.size());
  for (const auto& n : s.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
  // The exact law on the published wall: brute-force closest point, f = -k D n.
  const double surface = phantom_.Height(x - scene_.origin.x(), y - scene_.origin.y()) + scene_.origin.z();
  const Eigen::Vector3d tool(x, y, surface + 0.005);
  std::size_t best = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto wall = [&](std::size_t k) {
      return Eigen::Vector3d(s.xyz[k].cast<double>() + Eigen::Vector3d(0, 0, 0.01));
    };
    if ((wall(i) - tool).norm() < (wall(best) - tool).norm()) best = i;
  }
  const Eigen::Vector3d n = s.normals[best].cast<double>();
  const double dist = n.dot(tool - (s.xyz[best].cast<double>() + Eigen::Vector3d(0, 0, 0.01)));
  const Eigen::Vector3d expected = -160.0 * dist * n;
  const Eigen::Vector3d truth = phantom_.Normal(x - scene_.origin.x(), y - scene_.origin.y());
  for (std::size_t i = first; i < below.size(); ++i) {
    const Eigen::Vector3d f = below[i].force;
    ASSERT_LT((f - expected).norm(), 1e-5) << i;  // float storage of the published points
    // Against the truth: 5 mm beyond a wall 10 mm above the true surface, less the smoothing of the hill.
    ASSERT_NEAR(f.norm(), 160.0 * 0.005, 0.2) << i;
    ASSERT_LT(std::acos(f.normalized().dot(truth)) * 180.0 / M_PI, 8.0) << i;
    ASSERT_TRUE(contact[i].in_contact);
    ASSERT_NEAR(contact[i].normal_force, -dist, 1e-6);
  }
}

TEST_F(PointCloudFrvfTest, RefusesAStiffnessAboveThePassivityBound) {
  auto& d = h_.Create(Manifest({{"stiffness_n_per_m", 1200}}, 0.03, 0.0, 0.015, 0.005, 0.01));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  const std::string& e = d.FindInstance("vf_above")->stats().last_error;
  EXPECT_NE(e.find("/instances/5/config/stiffness_n_per_m: expected at most 2 b / T = 2 * 0.5 N s/m / 0.001 s = 1000 "
                   "N/m (Colgate & Schenkel's passivity bound"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("got 1200"), std::string::npos) << e;
}

TEST_F(PointCloudFrvfTest, AHigherStiffnessIsAcceptedWhenTheDeviceHasMoreDamping) {
  auto& d = h_.Create(
      Manifest({{"stiffness_n_per_m", 1200}, {"device_damping_ns_per_m", 0.6}}, 0.03, 0.0, 0.015, 0.005, 0.01));
  EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
}

TEST_F(PointCloudFrvfTest, RunsAreBitForBitRepeatable) {
  std::vector<std::vector<msg::Wrench>> runs;
  for (int k = 0; k < 2; ++k) {
    testing::DeploymentHarness h{{RSOI_PLUGIN_DIR}, testing::CurrentTestName() + std::to_string(k)};
    auto& d = h.Create(Manifest({{"build_latency_s", 0.02}, {"leaf_m", 0.0}}, 0.02, 0.005, 0.015, 0.004, 0.1));
    auto& fb = h.Tap(d, "vf_below", "wrench");
    ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
    runs.push_back(testing::Drain<msg::Wrench>(fb));
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (std::size_t i = 0; i < runs[0].size(); ++i) ASSERT_EQ(runs[0][i].force, runs[1][i].force) << i;
  EXPECT_GT(runs[0].back().force.norm(), 0.5);
}

}  // namespace
}  // namespace rsoi
