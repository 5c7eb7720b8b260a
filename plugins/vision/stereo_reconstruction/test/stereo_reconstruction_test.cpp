// Whole-deployment tests: the simulated camera feeds the reconstruction; outputs read back.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

const std::string kPhantom = std::string(RSOI_PHANTOM_DIR) + "/prostate.json";

const float* Floats(const msg::Image& image) { return reinterpret_cast<const float*>(image.data->data()); }

json Manifest(const json& camera, const json& recon, double duration, bool with_info = true) {
  json m = testing::DeploymentHarness::Manifest(duration);
  json cam = camera;
  cam["phantom"] = kPhantom;
  m["instances"] = {{{"id", "cam"}, {"plugin", "stereo_camera_sim"}, {"config", cam}},
                    {{"id", "recon"}, {"plugin", "stereo_reconstruction"}, {"config", recon}}};
  m["connections"] = {{{"from", "cam.stereo"}, {"to", "recon.stereo"}}};
  if (with_info) m["connections"].push_back({{"from", "cam.camera_info"}, {"to", "recon.camera_info"}});
  return m;
}

class StereoReconstructionTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
};

// 320 x 192, f = 246 px, B = 0.12 m: the phantom lies at disparities ~44-50 px.
const json kCamera = {{"width", 320}, {"height", 192}, {"noise_std", 2.0}, {"seed", 5}};
const json kRecon = {{"block_size", 9}, {"max_disparity", 64}, {"roi", {{120, 70}, {210, 70}, {210, 150}, {120, 150}}}};

TEST_F(StereoReconstructionTest, CloudMatchesTheGroundTruthDepthOfTheSimulatedPhantom) {
  auto& d = h_.Create(Manifest(kCamera, kRecon, 0.1));
  auto& cloud_tap = h_.Tap(d, "recon", "cloud");
  auto& disp_tap = h_.Tap(d, "recon", "disparity");
  auto& depth_tap = h_.Tap(d, "cam", "depth");
  auto& info_tap = h_.Tap(d, "cam", "camera_info");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto clouds = testing::Drain<msg::PointCloud>(cloud_tap);
  const auto disparities = testing::Drain<msg::Image>(disp_tap);
  const auto depths = testing::Drain<msg::Image>(depth_tap);
  const auto infos = testing::Drain<msg::CameraInfo>(info_tap);
  ASSERT_EQ(clouds.size(), 3u) << "one reconstruction per camera frame (30 Hz for 0.1 s)";
  ASSERT_EQ(disparities.size(), 3u);
  const msg::PointCloud& cloud = clouds.back();
  const msg::Image& disparity = disparities.back();
  EXPECT_EQ(cloud.header.frame_id, "camera_left");
  EXPECT_EQ(cloud.header.stamp_ns, depths.back().header.stamp_ns);
  EXPECT_EQ(disparity.encoding, "32FC1");
  EXPECT_EQ(disparity.width, 320u);
  EXPECT_EQ(disparity.stride, 320u * 4u);
  const int roi = 91 * 81;
  ASSERT_GT(cloud.size(), 0.9 * roi);
  ASSERT_LE(cloud.size(), static_cast<std::size_t>(roi));
  const auto& pts = *cloud.data;
  ASSERT_EQ(pts.rgb.size(), pts.size());
  ASSERT_EQ(pts.row.size(), pts.size());
  ASSERT_EQ(pts.col.size(), pts.size());
  const float* gt = Floats(depths.back());
  const float* disp = Floats(disparity);
  const double f = infos.back().p[0];
  double sq = 0.0;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const std::size_t i = static_cast<std::size_t>(pts.row[k]) * 320 + static_cast<std::size_t>(pts.col[k]);
    ASSERT_GE(pts.col[k], 120);
    ASSERT_LE(pts.col[k], 210);
    ASSERT_TRUE(pts.xyz[k].allFinite());
    EXPECT_NEAR(pts.xyz[k].z(), f * 0.12 / disp[i], 1e-4) << "the cloud is the disparity image reprojected";
    const double e = pts.xyz[k].z() - gt[i];
    sq += e * e;
  }
  const double rms = std::sqrt(sq / static_cast<double>(pts.size()));
  std::cout << "320x192: " << pts.size() << " points of " << roi << ", RMS depth error " << rms * 1e3 << " mm\n";
  EXPECT_LT(rms, 0.01) << "a 1 px error at d = 47 px is 13 mm; most pixels must be far better";
  for (float v : std::vector<float>(disp, disp + 320 * 192)) ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
}

TEST_F(StereoReconstructionTest, WithoutCameraInfoNothingIsPublishedAndNothingFails) {
  auto& d = h_.Create(Manifest(kCamera, kRecon, 0.1, false));
  auto& cloud_tap = h_.Tap(d, "recon", "cloud");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_TRUE(testing::Drain<msg::PointCloud>(cloud_tap).empty());
}

TEST_F(StereoReconstructionTest, TheInterpolationFillsHolesInsideTheRoiOnly) {
  // A strict texture threshold leaves holes in the block matcher's result.
  json strict = kRecon;
  strict["texture_threshold"] = 800;
  strict.erase("roi");
  json no_interp = strict;
  no_interp["interpolate"] = false;
  json in_roi = strict;
  in_roi["roi"] = kRecon["roi"];
  std::vector<msg::Image> out;
  for (const json& r : {no_interp, strict, in_roi}) {
    auto& d = h_.Create(Manifest(kCamera, r, 0.02));
    auto& tap = h_.Tap(d, "recon", "disparity");
    ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
    const auto images = testing::Drain<msg::Image>(tap);
    ASSERT_EQ(images.size(), 1u);
    out.push_back(images[0]);
  }
  int holes = 0, filled = 0, filled_outside_roi = 0;
  for (int y = 0; y < 192; ++y) {
    for (int x = 0; x < 320; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * 320 + static_cast<std::size_t>(x);
      const float raw = Floats(out[0])[i];
      const bool inside = x >= 120 && x <= 210 && y >= 70 && y <= 150;
      if (raw > 0.0f) {
        ASSERT_EQ(Floats(out[1])[i], raw) << "valid disparities are kept";
        continue;
      }
      ++holes;
      filled += Floats(out[1])[i] > 0.0f ? 1 : 0;
      if (!inside && Floats(out[2])[i] > 0.0f) ++filled_outside_roi;
    }
  }
  std::cout << holes << " holes, " << filled << " filled over the whole image\n";
  EXPECT_GT(holes, 2000) << "the strict texture threshold must leave holes for this test to mean anything";
  EXPECT_GT(filled, holes / 10);
  EXPECT_LT(filled, holes);
  EXPECT_EQ(filled_outside_roi, 0);
}

TEST_F(StereoReconstructionTest, BadConfigIsRefusedNamingThePointer) {
  json r = kRecon;
  r["block_size"] = 12;
  auto& d = h_.Create(Manifest(kCamera, r, 0.04));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  const std::string err = d.FindInstance("recon")->stats().last_error;
  EXPECT_NE(err.find("/instances/1/config/block_size: expected an odd number, got 12"), std::string::npos) << err;

  r = kRecon;
  r["calibration"] = "no_such_calibration.json";
  auto& d2 = h_.Create(Manifest(kCamera, r, 0.04));
  EXPECT_EQ(d2.Run(), framework::ExitCode::kSetup);
  const std::string err2 = d2.FindInstance("recon")->stats().last_error;
  EXPECT_NE(err2.find("/instances/1/config/calibration"), std::string::npos) << err2;
}

}  // namespace
}  // namespace rsoi
