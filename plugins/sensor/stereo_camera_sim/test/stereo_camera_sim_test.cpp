// Whole-deployment tests: what the plugin publishes, read back from its ports.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/camera_sim/pinhole.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/phantom/phantom.hpp"

namespace rsoi {
namespace {

using camera_sim::Pinhole;
using nlohmann::json;

const std::string kPhantom = std::string(RSOI_PHANTOM_DIR) + "/prostate.json";

std::vector<float> Floats(const msg::Image& image) {
  std::vector<float> out(image.data->size() / sizeof(float));
  std::memcpy(out.data(), image.data->data(), image.data->size());
  return out;
}

// The left camera the plugin should build from `config` (eye/target/up defaults of plugin.json).
Pinhole LeftCamera(const msg::CameraInfo& info, const json& config) {
  const auto v = [&](const char* key, std::vector<double> fallback) {
    const auto x = config.value(key, fallback);
    return Eigen::Vector3d(x[0], x[1], x[2]);
  };
  Pinhole cam;
  cam.width = static_cast<int>(info.width);
  cam.height = static_cast<int>(info.height);
  cam.fx = info.k[0];
  cam.fy = info.k[4];
  cam.cx = info.k[2];
  cam.cy = info.k[5];
  cam.pose = camera_sim::LookAt(v("eye", {0.07, -0.34, 0.5}), v("target", {0.07, 0.06, 0.015}), v("up", {0, 0, 1}));
  return cam;
}

struct Frames {
  std::vector<msg::StereoImage> stereo;
  std::vector<msg::CameraInfo> info;
  std::vector<msg::Image> depth;
};

class StereoCameraSimTest : public ::testing::Test {
 protected:
  static json Deployment(json config, double duration, const std::optional<Eigen::Vector3d>& tool_in_robot) {
    config["phantom"] = kPhantom;
    json m = testing::DeploymentHarness::Manifest(duration);
    m["instances"] = {{{"id", "cam"}, {"plugin", "stereo_camera_sim"}, {"config", config}}};
    if (tool_in_robot) {
      const Eigen::Vector3d& p = *tool_in_robot;
      m["instances"].push_back(
          {{"id", "arm"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", {p.x(), p.y(), p.z()}}}}});
      m["connections"] = {{{"from", "arm.measured_cp"}, {"to", "cam.tool_pose"}, {"max_age", 0.005}}};
    }
    return m;
  }
  Frames Run(const json& manifest) {
    auto& d = h_.Create(manifest);
    auto& stereo = h_.Tap(d, "cam", "stereo");
    auto& info = h_.Tap(d, "cam", "camera_info");
    auto& depth = h_.Tap(d, "cam", "depth");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    return {testing::Drain<msg::StereoImage>(stereo), testing::Drain<msg::CameraInfo>(info),
            testing::Drain<msg::Image>(depth)};
  }
  Frames Run(const json& config, double duration, const std::optional<Eigen::Vector3d>& tool_in_robot = std::nullopt) {
    return Run(Deployment(config, duration, tool_in_robot));
  }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
  const phantom::Phantom phantom_ = phantom::Phantom::Load(kPhantom);
};

TEST_F(StereoCameraSimTest, PublishesConsistentImagesAndCameraInfoAt30Hz) {
  const auto f = Run({{"width", 160}, {"height", 96}, {"baseline_m", 0.1}, {"focal_px", 200.0}}, 0.5);
  ASSERT_EQ(f.stereo.size(), 15u);
  ASSERT_EQ(f.info.size(), 15u);
  ASSERT_EQ(f.depth.size(), 15u);
  const auto& s = f.stereo.back();
  for (const msg::Image* i : {&s.left, &s.right}) {
    EXPECT_EQ(i->width, 160u);
    EXPECT_EQ(i->height, 96u);
    EXPECT_EQ(i->stride, 480u);
    EXPECT_EQ(i->encoding, "rgb8");
    ASSERT_FALSE(i->empty());
    EXPECT_EQ(i->data->size(), 480u * 96u);
  }
  EXPECT_EQ(s.left.header.frame_id, "camera_left");
  EXPECT_EQ(s.right.header.frame_id, "camera_right");
  EXPECT_EQ(s.header.seq, 15u);
  EXPECT_EQ(f.stereo[1].header.stamp_ns - f.stereo[0].header.stamp_ns, 33'333'333);
  const auto& d = f.depth.back();
  EXPECT_EQ(d.encoding, "32FC1");
  EXPECT_EQ(d.stride, 640u);
  EXPECT_EQ(d.data->size(), 640u * 96u);
  const auto& info = f.info.back();
  EXPECT_EQ(info.k, (std::array<double, 9>{200, 0, 79.5, 0, 200, 47.5, 0, 0, 1}));
  EXPECT_EQ(info.p, (std::array<double, 12>{200, 0, 79.5, 0, 0, 200, 47.5, 0, 0, 0, 1, 0}));
  EXPECT_EQ(info.baseline_m, 0.1);
  EXPECT_EQ(info.header.frame_id, "camera_left");
}

TEST_F(StereoCameraSimTest, GroundTruthDepthMatchesTheHeightField) {
  const json config = {{"width", 320}, {"height", 192}, {"noise_std", 0.0}};
  const auto f = Run(config, 0.04);
  ASSERT_FALSE(f.depth.empty());
  const Pinhole cam = LeftCamera(f.info.back(), config);
  const auto depth = Floats(f.depth.back());
  double max_phantom = 0.0;
  double max_table = 0.0;
  int on_phantom = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const float z = depth[static_cast<std::size_t>(v * cam.width + u)];
      ASSERT_TRUE(std::isfinite(z)) << "the table is under every ray of this view, at " << u << "," << v;
      const Eigen::Vector3d p = cam.BackProject(u, v, z);
      const double error = std::abs(p.z() - phantom_.Height(p.x(), p.y()));
      if (phantom_.InFootprint(p.x(), p.y())) {
        max_phantom = std::max(max_phantom, error);
        ++on_phantom;
      } else {
        max_table = std::max(max_table, error);
      }
    }
  }
  std::cout << "depth vs Height: max |error| " << max_phantom * 1e6 << " um over " << on_phantom << " phantom pixels, "
            << max_table * 1e6 << " um on the table\n";
  RecordProperty("max_depth_error_um", std::to_string(max_phantom * 1e6));
  EXPECT_GT(on_phantom, 1500);
  EXPECT_LT(max_phantom, 2e-5);
  EXPECT_LT(max_table, 2e-5);
}

TEST_F(StereoCameraSimTest, WithoutTheTableRaysThatMissThePhantomHaveNaNDepth) {
  const json config = {{"width", 160}, {"height", 96}, {"table", false}};
  const auto f = Run(config, 0.04);
  const Pinhole cam = LeftCamera(f.info.back(), config);
  const auto depth = Floats(f.depth.back());
  int nan = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const float z = depth[static_cast<std::size_t>(v * cam.width + u)];
      if (std::isnan(z)) {
        ++nan;
        continue;
      }
      const Eigen::Vector3d p = cam.BackProject(u, v, z);
      EXPECT_TRUE(phantom_.InFootprint(p.x(), p.y()));
    }
  }
  EXPECT_GT(nan, cam.width * cam.height / 2);
  EXPECT_LT(nan, cam.width * cam.height);
}

TEST_F(StereoCameraSimTest, RenderingTheSameSceneTwiceIsByteIdentical) {
  const json config = {{"width", 160}, {"height", 96}, {"noise_std", 3.0}, {"seed", 42}};
  const auto a = Run(config, 0.2);
  const auto b = Run(config, 0.2);
  ASSERT_EQ(a.stereo.size(), b.stereo.size());
  for (std::size_t k = 0; k < a.stereo.size(); ++k) {
    EXPECT_EQ(*a.stereo[k].left.data, *b.stereo[k].left.data) << k;
    EXPECT_EQ(*a.stereo[k].right.data, *b.stereo[k].right.data) << k;
    EXPECT_EQ(*a.depth[k].data, *b.depth[k].data) << k;
  }
  EXPECT_NE(*a.stereo[0].left.data, *a.stereo[1].left.data) << "the noise changes from frame to frame";
  const auto c = Run({{"width", 160}, {"height", 96}, {"noise_std", 3.0}, {"seed", 43}}, 0.04);
  EXPECT_NE(*a.stereo[0].left.data, *c.stereo[0].left.data) << "another seed, other noise";
  EXPECT_EQ(*a.depth[0].data, *c.depth[0].data) << "depth carries no noise";
}

TEST_F(StereoCameraSimTest, NoiseHasTheConfiguredSpread) {
  const auto f = Run({{"width", 160}, {"height", 96}, {"noise_std", 4.0}}, 0.07);
  ASSERT_GE(f.stereo.size(), 2u);
  const auto& a = *f.stereo[0].left.data;
  const auto& b = *f.stereo[1].left.data;
  double sq = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k] < 12 || a[k] > 243) continue;  // away from clipping
    const double diff = static_cast<double>(a[k]) - static_cast<double>(b[k]);
    sq += diff * diff;
    ++n;
  }
  ASSERT_GT(n, 10000);
  EXPECT_NEAR(std::sqrt(sq / n / 2.0), 4.0, 0.2) << "the difference of two frames has sqrt(2) times the spread";
}

TEST_F(StereoCameraSimTest, TheToolTipAppearsWhereItShould) {
  const Eigen::Vector3d origin(0.3, -0.05, -0.02);                            // the phantom's corner in the robot frame
  const Eigen::Vector3d tip(0.08, 0.05, phantom_.Height(0.08, 0.05) + 0.01);  // above the valley, phantom frame
  const json config = {{"width", 320},
                       {"height", 192},
                       {"noise_std", 0.0},
                       {"phantom_origin_m", {origin.x(), origin.y(), origin.z()}},
                       {"tool_radius_m", 0.005}};
  const auto with = Run(config, 0.04, origin + tip);
  const auto without = Run(config, 0.04);
  const Pinhole left = LeftCamera(with.info.back(), config);
  const Pinhole right = camera_sim::RightOf(left, with.info.back().baseline_m);
  const auto depth_with = Floats(with.depth.back());
  const auto depth_without = Floats(without.depth.back());
  for (const Pinhole* cam : {&left, &right}) {
    const auto uvz = cam->Project(tip);
    ASSERT_TRUE(uvz);
    const int u = static_cast<int>(std::lround((*uvz)[0]));
    const int v = static_cast<int>(std::lround((*uvz)[1]));
    ASSERT_TRUE(u >= 0 && u < cam->width && v >= 0 && v < cam->height);
    const auto px = static_cast<std::size_t>(v * cam->width + u);
    const auto& img = cam == &left ? with.stereo.back().left : with.stereo.back().right;
    const auto& bare = cam == &left ? without.stereo.back().left : without.stereo.back().right;
    const std::uint8_t* rgb = img.data->data() + 3 * px;
    EXPECT_LE(std::abs(int{rgb[0]} - int{rgb[2]}), 12) << "grey tool, not pinkish tissue, at " << u << "," << v;
    EXPECT_NE(std::memcmp(rgb, bare.data->data() + 3 * px, 3), 0);
    if (cam == &left) {
      // Depth at the sphere's centre pixel: its front, about one radius nearer than the centre.
      const double expected = (*uvz)[2] * (1.0 - 0.005 / (tip - cam->origin()).norm());
      EXPECT_NEAR(depth_with[px], expected, 3e-4);
      EXPECT_GT(depth_without[px], depth_with[px] + 0.005);
    }
  }
  // Far from the tip, the images with and without the tool agree.
  EXPECT_EQ(std::memcmp(with.stereo.back().left.data->data(), without.stereo.back().left.data->data(), 3 * 320 * 20),
            0);
}

TEST_F(StereoCameraSimTest, AStaleToolPoseIsNotDrawn) {
  const Eigen::Vector3d tip(0.08, 0.05, phantom_.Height(0.08, 0.05) + 0.01);
  const json config = {{"width", 160}, {"height", 96}, {"noise_std", 0.0}};
  json m = Deployment(config, 0.3, tip);  // phantom_origin_m = 0: robot frame = phantom frame
  m["modes"] = {{"initial", "on"},
                {"sets", {{"on", {"arm"}}, {"off", json::array()}}},
                {"schedule", {{{"at", 0.1}, {"mode", "off"}}}}};
  const auto f = Run(m);
  ASSERT_EQ(f.depth.size(), 9u);
  const Pinhole cam = LeftCamera(f.info.back(), config);
  const auto uvz = cam.Project(tip);
  const auto px = static_cast<std::size_t>(std::lround((*uvz)[1]) * cam.width + std::lround((*uvz)[0]));
  EXPECT_LT(Floats(f.depth[1])[px], (*uvz)[2]) << "drawn while fresh";
  EXPECT_GT(Floats(f.depth.back())[px], (*uvz)[2]) << "gone once stale";
}

TEST_F(StereoCameraSimTest, ABadPhantomPathIsAConfigError) {
  json m = testing::DeploymentHarness::Manifest(0.04);
  m["instances"] = {
      {{"id", "cam"}, {"plugin", "stereo_camera_sim"}, {"config", {{"phantom", "no/such/phantom.json"}}}}};
  auto& d = h_.Create(m);
  EXPECT_NE(d.Run(), framework::ExitCode::kOk);
}

}  // namespace
}  // namespace rsoi
