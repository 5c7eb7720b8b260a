// stereo_files on real images: the opencv-doc chessboard set (glob, order, loop) and the
// Middlebury Aloe pair through stereo_reconstruction with its ground truth on a port.
#include <filesystem>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
const fs::path kData = RSOI_OPENCV_DATA_DIR;

class StereoFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kData / "aloeGT.png")) GTEST_SKIP() << kData << " has no aloeGT.png (install opencv-doc)";
  }
  static json One(const json& config, double duration) {
    json m = testing::DeploymentHarness::Manifest(duration);
    m["instances"] = {{{"id", "files"}, {"plugin", "stereo_files"}, {"config", config}}};
    return m;
  }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(StereoFilesTest, PlaysAGlobInNameOrderAndLoops) {
  const json config = {{"left", (kData / "left0*.jpg").string()},
                       {"right", (kData / "right0*.jpg").string()},
                       {"encoding", "mono8"},
                       {"focal_px", 530.0},
                       {"baseline_m", 0.08}};
  json m = One(config, 0.4);  // 12 ticks at 30 Hz: the 9 pairs left01..left09, then 01..03 again
  auto& d = h_.Create(m);
  auto& stereo = h_.Tap(d, "files", "stereo");
  auto& info = h_.Tap(d, "files", "camera_info");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto pairs = testing::Drain<msg::StereoImage>(stereo);
  const auto infos = testing::Drain<msg::CameraInfo>(info);
  ASSERT_EQ(pairs.size(), 12u);
  ASSERT_EQ(infos.size(), 12u);
  EXPECT_EQ(pairs[0].left.encoding, "mono8");
  EXPECT_EQ(pairs[0].left.width, 640u);
  EXPECT_EQ(pairs[0].left.stride, 640u);
  EXPECT_EQ(pairs[0].left.data->size(), 640u * 480u);
  EXPECT_EQ(pairs[9].left.data, pairs[0].left.data) << "looped: the same shared buffer again";
  EXPECT_NE(pairs[1].left.data, pairs[0].left.data);
  EXPECT_NE(*pairs[1].left.data, *pairs[0].left.data);
  EXPECT_EQ(pairs[11].header.seq, 12u);
  EXPECT_EQ(infos[0].p, (std::array<double, 12>{530, 0, 319.5, 0, 0, 530, 239.5, 0, 0, 0, 1, 0}));
  EXPECT_EQ(infos[0].baseline_m, 0.08);

  json once = config;
  once["loop"] = false;
  auto& d2 = h_.Create(One(once, 0.4));
  auto& stereo2 = h_.Tap(d2, "files", "stereo");
  ASSERT_EQ(d2.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(testing::Drain<msg::StereoImage>(stereo2).size(), 9u);
}

TEST_F(StereoFilesTest, BadConfigNamesThePointer) {
  json config = {{"left", (kData / "left0*.jpg").string()},
                 {"right", (kData / "right1*.jpg").string()},
                 {"focal_px", 530.0},
                 {"baseline_m", 0.08}};
  auto& d = h_.Create(One(config, 0.1));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  EXPECT_NE(d.FindInstance("files")->stats().last_error.find(
                "/instances/0/config/right: expected as many files as \"left\" (9), got 4"),
            std::string::npos)
      << d.FindInstance("files")->stats().last_error;
  config = {{"left", (kData / "aloeL.jpg").string()},
            {"right", (kData / "right01.jpg").string()},
            {"focal_px", 530.0},
            {"baseline_m", 0.08}};
  auto& d2 = h_.Create(One(config, 0.1));
  EXPECT_EQ(d2.Run(), framework::ExitCode::kSetup);
  EXPECT_NE(d2.FindInstance("files")->stats().last_error.find("/instances/0/config/right: expected 1282x1110"),
            std::string::npos)
      << d2.FindInstance("files")->stats().last_error;
  config = {{"left", "no_such_*.png"}, {"right", "no_such_*.png"}, {"focal_px", 530.0}, {"baseline_m", 0.08}};
  auto& d3 = h_.Create(One(config, 0.1));
  EXPECT_EQ(d3.Run(), framework::ExitCode::kSetup);
  EXPECT_NE(d3.FindInstance("files")->stats().last_error.find("/instances/0/config/left: expected the pattern"),
            std::string::npos)
      << d3.FindInstance("files")->stats().last_error;
}

TEST_F(StereoFilesTest, AloeThroughTheReconstructionScoresLikeThePipeline) {
  json m = testing::DeploymentHarness::Manifest(0.02);
  m["instances"] = {{{"id", "files"},
                     {"plugin", "stereo_files"},
                     {"config",
                      {{"left", (kData / "aloeL.jpg").string()},
                       {"right", (kData / "aloeR.jpg").string()},
                       {"ground_truth", (kData / "aloeGT.png").string()},
                       {"focal_px", 1000.0},
                       {"baseline_m", 0.16}}}},
                    {{"id", "recon"}, {"plugin", "stereo_reconstruction"}, {"config", json::object()}}};
  m["connections"] = {{{"from", "files.stereo"}, {"to", "recon.stereo"}},
                      {{"from", "files.camera_info"}, {"to", "recon.camera_info"}}};
  auto& d = h_.Create(m);
  auto& disp_tap = h_.Tap(d, "recon", "disparity");
  auto& gt_tap = h_.Tap(d, "files", "ground_truth");
  auto& cloud_tap = h_.Tap(d, "recon", "cloud");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto disp = testing::Drain<msg::Image>(disp_tap);
  const auto gt = testing::Drain<msg::Image>(gt_tap);
  const auto clouds = testing::Drain<msg::PointCloud>(cloud_tap);
  ASSERT_EQ(disp.size(), 1u);
  ASSERT_EQ(gt.size(), 1u);
  ASSERT_EQ(clouds.size(), 1u);
  const auto* dv = reinterpret_cast<const float*>(disp[0].data->data());
  const auto* gv = reinterpret_cast<const float*>(gt[0].data->data());
  long n = 0, bad = 0, invalid = 0, valid = 0;
  for (std::size_t i = 0; i < 1282u * 1110u; ++i) {
    valid += dv[i] > 0.0f ? 1 : 0;
    if (gv[i] == 0.0f) continue;
    ++n;
    if (!(dv[i] > 0.0f)) {
      ++invalid;
      ++bad;
    } else if (std::abs(dv[i] - gv[i]) > 1.0f) {
      ++bad;
    }
  }
  const double rate = static_cast<double>(bad) / static_cast<double>(n);
  std::printf("Aloe through stereo_files -> stereo_reconstruction: bad %.1f %%, invalid %.1f %%, %zu points\n",
              100.0 * rate, 100.0 * static_cast<double>(invalid) / static_cast<double>(n), clouds[0].size());
  EXPECT_EQ(clouds[0].size(), static_cast<std::size_t>(valid)) << "the whole image is the ROI: one point per disparity";
  EXPECT_LT(rate, 0.415) << "better than OpenCV's raw StereoBM on the same pair (41.5 %, aloe_test)";
}

}  // namespace
}  // namespace rsoi
