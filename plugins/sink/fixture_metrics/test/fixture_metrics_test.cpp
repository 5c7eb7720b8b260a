// fixture_metrics in a deployment: the forbidden region from the camera chain (stereo_camera_sim
// depth -> depth_to_cloud -> forbidden_region), tools parked at known heights above the phantom's
// true surface, and metrics.json read back: penetration below the true wall, the ticks counted
// inside the region, the fixture's normal and height errors against the phantom's truth.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "frvf_scene.hpp"
#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kPhantom = std::string(RSOI_PHANTOM_DIR) + "/prostate.json";
// The footprint's cell: the region's points (the 640 x 384 camera at about 0.4 m) are about
// 1.5 mm apart, so every 4 mm cell inside the region holds some and has all 8 neighbours.
constexpr double kCell = 0.004;

class FixtureMetricsTest : public ::testing::Test {
 protected:
  // A tool parked at (x, y), `height_m` above the true surface, for `duration` s; with the
  // point_cloud_frvf fixture on the region when `fixture`. Returns metrics.json.
  json Run(double x, double y, double height_m, bool fixture, double duration = 0.2) {
    json cam = scene_.CameraConfig();
    cam["phantom"] = kPhantom;
    const json poly = scene_.Polygon(phantom_, 0.01, 0.05, -0.02, 0.02);
    const json origin = {scene_.origin.x(), scene_.origin.y(), scene_.origin.z()};
    json m = testing::DeploymentHarness::Manifest(duration);
    m["instances"] = {
        {{"id", "cam"}, {"plugin", "stereo_camera_sim"}, {"config", cam}},
        {{"id", "d2c"}, {"plugin", "depth_to_cloud"}},
        {{"id", "fr"},
         {"plugin", "forbidden_region"},
         {"config", {{"roi", scene_.Roi(poly)}, {"polygon", poly}, {"camera_pose", scene_.CameraPose()}}}},
        {{"id", "arm"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", {x, y, Surface(x, y) + height_m}}}}},
        {{"id", "metrics"},
         {"plugin", "fixture_metrics"},
         {"config",
          {{"phantom", kPhantom},
           {"phantom_origin_m", origin},
           {"footprint_cell_m", kCell},
           {"plot_file", ""},
           {"label", "test"}}}}};
    m["connections"] = {{{"from", "cam.depth"}, {"to", "d2c.depth"}},
                        {{"from", "cam.camera_info"}, {"to", "d2c.camera_info"}},
                        {{"from", "d2c.cloud"}, {"to", "fr.cloud"}},
                        {{"from", "fr.region"}, {"to", "metrics.region"}},
                        {{"from", "arm.measured_cp"}, {"to", "metrics.tool_cp"}}};
    if (fixture) {
      m["instances"].push_back({{"id", "vf"}, {"plugin", "point_cloud_frvf"}, {"config", {{"build_latency_s", 0.0}}}});
      m["connections"].push_back({{"from", "fr.region"}, {"to", "vf.cloud"}});
      m["connections"].push_back({{"from", "arm.measured_cp"}, {"to", "vf.tool_cp"}});
      m["connections"].push_back({{"from", "vf.surface"}, {"to", "metrics.surface"}});
      m["connections"].push_back({{"from", "vf.wrench"}, {"to", "metrics.fixture_force"}});
    }
    auto& d = h_.Create(m);
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    std::ifstream in(fs::path(h_.output_dir()) / "metrics.json");
    EXPECT_TRUE(in.good()) << "metrics.json in " << h_.output_dir();
    return in.good() ? json::parse(in) : json::object();
  }

  double Surface(double x, double y) const {
    return phantom_.Height(x - scene_.origin.x(), y - scene_.origin.y()) + scene_.origin.z();
  }

  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
  testing::FrvfScene scene_{.width = 640, .height = 384};
  const phantom::Phantom phantom_ = phantom::Phantom::Load(kPhantom);
};

TEST_F(FixtureMetricsTest, ATipBelowTheWallInsideTheRegionIsMeasuredAgainstTheTrueSurface) {
  // 4 mm above the true surface: 6 mm beyond the wall (offset 10 mm), never into the tissue.
  const json m = Run(0.03, 0.0, 0.004, false);
  ASSERT_TRUE(m["penetration_max_m"].is_number()) << m.dump();
  EXPECT_NEAR(m["penetration_max_m"].get<double>(), 0.006, 1e-9);
  EXPECT_NEAR(m["wall_clearance_min_m"].get<double>(), -0.006, 1e-9);
  EXPECT_EQ(m["tissue_penetration_max_m"].get<double>(), 0.0) << "4 mm above the tissue";
  EXPECT_GT(m["region_points"].get<int>(), 100);
  EXPECT_EQ(m["cloud_points"], m["region_points"]) << "no fixture ran: the cloud is the region's";
  EXPECT_TRUE(m["normal_error_deg_mean"].is_null());
  EXPECT_FALSE(m["fixture_active"].get<bool>());
  EXPECT_EQ(m["label"], "test");
  EXPECT_EQ(m["offset_m"].get<double>(), 0.01);
  // Every tick from the region's first cloud on (the first tick or so has none yet) of the 200
  // is inside and beyond the wall.
  const auto inside = m["ticks_inside_region"].get<int>();
  EXPECT_GE(inside, 195);
  EXPECT_LE(inside, 200);
  EXPECT_EQ(m["ticks_beyond_wall"].get<int>(), inside);
}

TEST_F(FixtureMetricsTest, ATipAboveTheWallHasAPositiveClearanceAndNoPenetration) {
  const json m = Run(0.03, 0.0, 0.015, false);
  ASSERT_TRUE(m["penetration_max_m"].is_number()) << m.dump();
  EXPECT_EQ(m["penetration_max_m"].get<double>(), 0.0);
  EXPECT_NEAR(m["wall_clearance_min_m"].get<double>(), 0.005, 1e-9);
  EXPECT_GE(m["ticks_inside_region"].get<int>(), 195);
  EXPECT_EQ(m["ticks_beyond_wall"].get<int>(), 0);
}

TEST_F(FixtureMetricsTest, OutsideTheRegionNothingIsMeasured) {
  // x = 0.09 is 40 mm beyond the region's x range [0.01, 0.05]: below the wall, but not inside.
  const json m = Run(0.09, 0.0, 0.002, false);
  EXPECT_EQ(m["ticks_inside_region"].get<int>(), 0);
  EXPECT_EQ(m["ticks_beyond_wall"].get<int>(), 0);
  EXPECT_TRUE(m["penetration_max_m"].is_null());
  EXPECT_TRUE(m["wall_clearance_min_m"].is_null());
  EXPECT_TRUE(m["tissue_penetration_max_m"].is_null());
}

TEST_F(FixtureMetricsTest, TheFixturesNormalsAndHeightsAreComparedWithThePhantomsTruth) {
  const json m = Run(0.03, 0.0, 0.004, true);
  EXPECT_TRUE(m["fixture_active"].get<bool>());
  ASSERT_TRUE(m["normal_error_deg_mean"].is_number()) << m.dump();
  EXPECT_GT(m["cloud_points"].get<int>(), 50);
  EXPECT_LT(m["cloud_points"].get<int>(), m["region_points"].get<int>()) << "the fixture's downsampled wall";
  // Ground-truth depth: the fixture's filtered points lie on the true surface within a
  // millimetre, and its estimated normals within 10 degrees of the true ones on average.
  EXPECT_LT(m["surface_height_error_mean_m"].get<double>(), 0.001);
  EXPECT_GE(m["surface_height_error_mean_m"].get<double>(), 0.0);
  EXPECT_LT(m["normal_error_deg_mean"].get<double>(), 10.0);
  EXPECT_GE(m["normal_error_deg_max"].get<double>(), m["normal_error_deg_mean"].get<double>());
  EXPECT_GT(m["normal_error_deg_mean"].get<double>(), 0.0) << "estimated normals are not exact";
}

}  // namespace
}  // namespace rsoi
