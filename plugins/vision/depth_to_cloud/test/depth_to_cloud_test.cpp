// depth_to_cloud in a deployment, fed by stereo_camera_sim's ground-truth depth: every point is
// its pixel's depth back-projected through K, with the left image's colour; stride skips rows and
// columns; noise is seeded (identical reruns) and of the configured size.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

struct Frame {
  msg::Image depth;
  msg::CameraInfo info;
  msg::StereoImage stereo;
  msg::PointCloud cloud;
};

class DepthToCloudTest : public ::testing::Test {
 protected:
  /// One camera frame and the cloud made of it.
  Frame Run(const json& config) {
    // A small frame of stereo_camera_sim's default view of the prostate phantom.
    json cam = {{"width", 160}, {"height", 96}, {"horizontal_fov_deg", 66.0}};
    cam["phantom"] = std::string(RSOI_PHANTOM_DIR) + "/prostate.json";
    cam["seed"] = 5;
    json m = testing::DeploymentHarness::Manifest(0.01);  // the frame at t = 0 only
    m["instances"] = {{{"id", "cam"}, {"plugin", "stereo_camera_sim"}, {"config", cam}},
                      {{"id", "d2c"}, {"plugin", "depth_to_cloud"}, {"config", config}}};
    m["connections"] = {{{"from", "cam.depth"}, {"to", "d2c.depth"}},
                        {{"from", "cam.camera_info"}, {"to", "d2c.camera_info"}},
                        {{"from", "cam.stereo"}, {"to", "d2c.stereo"}}};
    auto& d = h_.Create(m);
    auto& depth = h_.Tap(d, "cam", "depth");
    auto& info = h_.Tap(d, "cam", "camera_info");
    auto& stereo = h_.Tap(d, "cam", "stereo");
    auto& cloud = h_.Tap(d, "d2c", "cloud");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    Frame f;
    const auto depths = testing::Drain<msg::Image>(depth);
    const auto infos = testing::Drain<msg::CameraInfo>(info);
    const auto pairs = testing::Drain<msg::StereoImage>(stereo);
    const auto clouds = testing::Drain<msg::PointCloud>(cloud);
    EXPECT_EQ(clouds.size(), 1u);
    if (depths.empty() || infos.empty() || pairs.empty() || clouds.empty()) return f;
    f = {depths[0], infos[0], pairs[0], clouds[0]};
    return f;
  }

  static float DepthAt(const msg::Image& d, int r, int c) {
    float z = 0;
    std::memcpy(&z, d.data->data() + static_cast<std::size_t>(r) * d.stride + 4u * static_cast<std::size_t>(c), 4);
    return z;
  }

  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(DepthToCloudTest, EveryPointIsItsPixelBackProjectedWithItsColour) {
  const Frame f = Run({{"noise_std_m", 0.0}});
  ASSERT_NE(f.cloud.data, nullptr);
  const auto& pts = *f.cloud.data;
  ASSERT_EQ(f.depth.encoding, "32FC1");
  std::size_t surface = 0;
  for (int r = 0; r < static_cast<int>(f.depth.height); ++r) {
    for (int c = 0; c < static_cast<int>(f.depth.width); ++c) {
      const float z = DepthAt(f.depth, r, c);
      if (z > 0.0f && std::isfinite(z)) ++surface;
    }
  }
  ASSERT_GT(surface, 1000u);
  ASSERT_EQ(pts.size(), surface) << "one point per pixel with a surface";
  ASSERT_EQ(pts.row.size(), pts.size());
  ASSERT_EQ(pts.rgb.size(), pts.size()) << "the stereo input was fresh: every point has a colour";
  EXPECT_TRUE(pts.normals.empty());
  EXPECT_EQ(f.cloud.header.frame_id, f.depth.header.frame_id);
  const double fx = f.info.k[0], fy = f.info.k[4], cx = f.info.k[2], cy = f.info.k[5];
  const msg::Image& left = f.stereo.left;
  for (std::size_t i = 0; i < pts.size(); i += 97) {
    const int r = pts.row[i], c = pts.col[i];
    const double z = DepthAt(f.depth, r, c);
    EXPECT_FLOAT_EQ(pts.xyz[i].z(), static_cast<float>(z));
    EXPECT_NEAR(pts.xyz[i].x(), z * (c - cx) / fx, 1e-6);
    EXPECT_NEAR(pts.xyz[i].y(), z * (r - cy) / fy, 1e-6);
    const std::uint8_t* p =
        left.data->data() + static_cast<std::size_t>(r) * left.stride + 3u * static_cast<std::size_t>(c);
    EXPECT_EQ(pts.rgb[i], (std::array<std::uint8_t, 3>{p[0], p[1], p[2]}));
  }
}

TEST_F(DepthToCloudTest, StrideKeepsEveryNthRowAndColumn) {
  const Frame full = Run({{"noise_std_m", 0.0}});
  const Frame half = Run({{"noise_std_m", 0.0}, {"stride", 2}});
  ASSERT_NE(half.cloud.data, nullptr);
  const auto& pts = *half.cloud.data;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_EQ(pts.row[i] % 2, 0);
    ASSERT_EQ(pts.col[i] % 2, 0);
  }
  EXPECT_NEAR(static_cast<double>(pts.size()) / static_cast<double>(full.cloud.size()), 0.25, 0.02);
}

TEST_F(DepthToCloudTest, NoiseIsSeededAndOfTheConfiguredSize) {
  const Frame clean = Run({{"noise_std_m", 0.0}});
  const Frame a = Run({{"noise_std_m", 0.001}, {"seed", 3}});
  const Frame b = Run({{"noise_std_m", 0.001}, {"seed", 3}});
  const Frame c = Run({{"noise_std_m", 0.001}, {"seed", 4}});
  ASSERT_NE(a.cloud.data, nullptr);
  ASSERT_EQ(a.cloud.size(), clean.cloud.size());
  EXPECT_EQ(a.cloud.data->xyz, b.cloud.data->xyz) << "one seed, one cloud";
  EXPECT_NE(a.cloud.data->xyz, c.cloud.data->xyz) << "another seed, other noise";
  double sum2 = 0.0;
  for (std::size_t i = 0; i < a.cloud.size(); ++i) {
    const double e = a.cloud.data->xyz[i].z() - clean.cloud.data->xyz[i].z();
    sum2 += e * e;
  }
  EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(a.cloud.size())), 0.001, 0.0001);
}

}  // namespace
}  // namespace rsoi
