#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

class ImageWriterTest : public ::testing::Test {
 protected:
  std::vector<msg::StereoImage> Run(const json& writer, double duration) {
    json m = testing::DeploymentHarness::Manifest(duration);
    m["instances"] = {
        {{"id", "camera"}, {"plugin", "stereo_camera_sim"}, {"config", {{"width", 64}, {"height", 48}, {"seed", 3}}}},
        {{"id", "writer"}, {"plugin", "image_writer"}, {"config", writer}}};
    // The stereo camera's depth image is 32FC1 (not writable); its left image comes through stereo.
    m["connections"] = {{{"from", "camera.depth"}, {"to", "writer.image"}, {"policy", "queue"}, {"depth", 8}}};
    auto& d = h_.Create(m);
    auto& t = h_.Tap(d, "camera", "stereo");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    return testing::Drain<msg::StereoImage>(t);
  }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR, RSOI_SCRIPT_PLUGIN_DIR},
                                testing::CurrentTestName()};
};

TEST_F(ImageWriterTest, AnUnwritableEncodingWritesNothingAndKeepsRunning) {
  (void)Run({{"file", "depth.png"}}, 0.2);
  EXPECT_FALSE(std::filesystem::exists(h_.output_dir() + "/depth.png"));
}

// The camera's left image reaches an Image port through stiffness_map (no palpations: the plain video).
TEST_F(ImageWriterTest, WritesEveryNthTheLastAndAVideo) {
  json m = testing::DeploymentHarness::Manifest(0.5);
  m["instances"] = {
      {{"id", "camera"}, {"plugin", "stereo_camera_sim"}, {"config", {{"width", 64}, {"height", 48}, {"seed", 3}}}},
      {{"id", "map"},
       {"plugin", "stiffness_map"},
       {"config", {{"roi_m", {0, 0, 0.01, 0.01}}, {"texel_m", 0.001}, {"colour_bar", false}}}},
      {{"id", "script"},
       {"plugin", "test_palpation_script"},
       {"config",
        {{"palpations", json::array()}, {"camera_translation", {0, 0, 0}}, {"camera_rotation_xyzw", {0, 0, 0, 1}}}}},
      {{"id", "writer"},
       {"plugin", "image_writer"},
       {"config", {{"file", "left.png"}, {"every", 4}, {"video", "left.avi"}}}}};
  m["connections"] = {{{"from", "camera.stereo"}, {"to", "map.stereo"}},
                      {{"from", "camera.camera_info"}, {"to", "map.camera_info"}},
                      {{"from", "script.estimate"}, {"to", "map.estimate"}},
                      {{"from", "script.camera_to_robot"}, {"to", "map.camera_to_robot"}},
                      {{"from", "map.overlay_left"}, {"to", "writer.image"}, {"policy", "queue"}, {"depth", 8}}};
  auto& d = h_.Create(m);
  auto& t = h_.Tap(d, "map", "overlay_left");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto frames = testing::Drain<msg::Image>(t);
  ASSERT_EQ(frames.size(), 15u);  // 0.5 s at 30 Hz
  const std::string dir = h_.output_dir();
  // Numbered: images 1, 5, 9, 13.
  for (int n : {1, 5, 9, 13}) {
    char name[32];
    std::snprintf(name, sizeof name, "/left_%06d.png", n);
    EXPECT_TRUE(std::filesystem::exists(dir + name)) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/left_000002.png"));
  // The last one, lossless: the same pixels as the last image (rgb8 written as PNG's BGR order).
  const cv::Mat png = cv::imread(dir + "/left.png", cv::IMREAD_COLOR);
  ASSERT_EQ(png.cols, 64);
  ASSERT_EQ(png.rows, 48);
  const msg::Image& last = frames.back();
  for (int y = 0; y < 48; y += 7) {
    for (int x = 0; x < 64; x += 5) {
      const std::uint8_t* p = last.data->data() + y * last.stride + 3 * x;
      EXPECT_EQ(png.at<cv::Vec3b>(y, x), cv::Vec3b(p[2], p[1], p[0]));
    }
  }
  // The video: OpenCV's own MJPEG writer; read back with OpenCV's own MJPEG reader.
  cv::VideoCapture video(dir + "/left.avi", cv::CAP_OPENCV_MJPEG);
  ASSERT_TRUE(video.isOpened());
  int count = 0;
  cv::Mat frame;
  while (video.read(frame)) {
    EXPECT_EQ(frame.cols, 64);
    ++count;
  }
  EXPECT_EQ(count, 15);
}

// Float images (the camera's 32FC1 depth, a disparity) leave the process as 32-bit TIFF or PFM,
// every value as it was.
TEST_F(ImageWriterTest, AFloatImageGoesToTiffAndPfmExactly) {
  for (const char* file : {"depth.tiff", "depth.pfm"}) {
    SCOPED_TRACE(file);
    json m = testing::DeploymentHarness::Manifest(0.2);
    m["instances"] = {
        {{"id", "camera"}, {"plugin", "stereo_camera_sim"}, {"config", {{"width", 64}, {"height", 48}, {"seed", 3}}}},
        {{"id", "writer"}, {"plugin", "image_writer"}, {"config", {{"file", file}}}}};
    m["connections"] = {{{"from", "camera.depth"}, {"to", "writer.image"}, {"policy", "queue"}, {"depth", 8}}};
    auto& d = h_.Create(m);
    auto& t = h_.Tap(d, "camera", "depth");
    ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
    const auto frames = testing::Drain<msg::Image>(t);
    ASSERT_FALSE(frames.empty());
    const msg::Image& last = frames.back();
    ASSERT_EQ(last.encoding, "32FC1");
    const cv::Mat read = cv::imread(h_.output_dir() + "/" + file, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(read.type(), CV_32FC1);
    ASSERT_EQ(read.cols, 64);
    ASSERT_EQ(read.rows, 48);
    const cv::Mat sent(48, 64, CV_32FC1, const_cast<std::uint8_t*>(last.data->data()), last.stride);
    int finite = 0;
    for (int r = 0; r < 48; ++r) {
      for (int c = 0; c < 64; ++c) {
        const float a = sent.at<float>(r, c), b = read.at<float>(r, c);
        if (std::isfinite(a)) ++finite;
        EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << r << "," << c << ": " << a << " vs " << b;
      }
    }
    EXPECT_GT(finite, 0);
  }
}

TEST_F(ImageWriterTest, AFileNameThatIsNotAPngIsRefused) {
  json m = testing::DeploymentHarness::Manifest(0.1);
  m["instances"] = {{{"id", "camera"}, {"plugin", "stereo_camera_sim"}, {"config", {{"width", 16}, {"height", 12}}}},
                    {{"id", "writer"}, {"plugin", "image_writer"}, {"config", {{"file", "x.jpg"}}}}};
  m["connections"] = {{{"from", "camera.depth"}, {"to", "writer.image"}}};
  auto& d = h_.Create(m);
  EXPECT_NE(d.Run(), framework::ExitCode::kOk);
}

}  // namespace
}  // namespace rsoi
