// cloud_writer: the depth camera's cloud to PCD and PLY (binary and ASCII), read back by PCL
// point for point; a file of another kind is refused.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

class CloudWriterTest : public ::testing::Test {
 protected:
  json Manifest(const json& writer) {
    json m = testing::DeploymentHarness::Manifest(0.1);
    m["instances"] = {
        {{"id", "camera"}, {"plugin", "stereo_camera_sim"}, {"config", {{"width", 32}, {"height", 24}, {"seed", 3}}}},
        {{"id", "cloud"}, {"plugin", "depth_to_cloud"}, {"config", {{"stride", 2}}}},
        {{"id", "writer"}, {"plugin", "cloud_writer"}, {"config", writer}}};
    m["connections"] = {{{"from", "camera.depth"}, {"to", "cloud.depth"}},
                        {{"from", "camera.camera_info"}, {"to", "cloud.camera_info"}},
                        {{"from", "camera.stereo"}, {"to", "cloud.stereo"}},
                        {{"from", "cloud.cloud"}, {"to", "writer.cloud"}, {"policy", "queue"}, {"depth", 8}}};
    return m;
  }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(CloudWriterTest, TheLastCloudReadsBackFromPcdAndPlyPointForPoint) {
  for (const json& config : {json{{"file", "c.pcd"}}, json{{"file", "c_ascii.pcd"}, {"binary", false}},
                             json{{"file", "c.ply"}}, json{{"file", "c_ascii.ply"}, {"binary", false}}}) {
    SCOPED_TRACE(config.dump());
    auto& d = h_.Create(Manifest(config));
    auto& tap = h_.Tap(d, "cloud", "cloud");
    ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
    const auto clouds = testing::Drain<msg::PointCloud>(tap);
    ASSERT_FALSE(clouds.empty());
    const msg::PointCloudData& last = *clouds.back().data;
    ASSERT_GT(last.size(), 10u);
    ASSERT_EQ(last.rgb.size(), last.size()) << "the camera's colours come with the points";
    const std::string file = h_.output_dir() + "/" + config["file"].get<std::string>();
    pcl::PointCloud<pcl::PointXYZRGB> read;
    const int rc = file.ends_with(".pcd") ? pcl::io::loadPCDFile(file, read) : pcl::io::loadPLYFile(file, read);
    ASSERT_EQ(rc, 0);
    ASSERT_EQ(read.size(), last.size());
    const bool exact = config.value("binary", true);  // ASCII keeps 8 significant digits
    for (std::size_t i = 0; i < last.size(); ++i) {
      if (exact) {
        EXPECT_EQ(read[i].x, last.xyz[i].x()) << i;
        EXPECT_EQ(read[i].z, last.xyz[i].z()) << i;
      } else {
        EXPECT_NEAR(read[i].x, last.xyz[i].x(), 1e-6f) << i;
        EXPECT_NEAR(read[i].z, last.xyz[i].z(), 1e-6f) << i;
      }
      EXPECT_EQ(read[i].r, last.rgb[i][0]) << i;
      EXPECT_EQ(read[i].b, last.rgb[i][2]) << i;
    }
  }
}

TEST_F(CloudWriterTest, AFileOfAnotherKindIsRefused) {
  auto& d = h_.Create(Manifest({{"file", "c.xyz"}}));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  EXPECT_NE(d.FindInstance("writer")->stats().last_error.find(
                "/instances/2/config/file: expected a file name ending in .pcd or .ply, got \"c.xyz\""),
            std::string::npos)
      << d.FindInstance("writer")->stats().last_error;
}

}  // namespace
}  // namespace rsoi
