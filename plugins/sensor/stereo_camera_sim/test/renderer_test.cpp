// The renderer called directly: geometry, timing and sample PNGs.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <optional>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "renderer.hpp"
#include "rsoi/camera_sim/pinhole.hpp"

namespace rsoi::stereo_camera_sim {
namespace {

using camera_sim::FocalFromFov;
using camera_sim::LookAt;
using camera_sim::MakePinhole;

const std::string kPhantom = std::string(RSOI_PHANTOM_DIR) + "/prostate.json";

// The plugin's default view (plugin.json defaults).
Pinhole DefaultLeft(int width, int height) {
  const auto pose = LookAt({0.07, -0.34, 0.5}, {0.07, 0.06, 0.015}, {0, 0, 1});
  return MakePinhole(width, height, FocalFromFov(width, 66.0), pose);
}

SceneOptions DefaultScene() {
  SceneOptions s;
  s.lighting.direction = Eigen::Vector3d(-0.3, -0.4, 1.0).normalized();
  return s;
}

TEST(StereoSimRenderer, TheSphereBoxHoldsEveryPixelTheSphereCovers) {
  const Pinhole cam = DefaultLeft(320, 192);
  const ToolTip tool{{0.02, 0.1, 0.03}, 0.01, {0.7, 0.7, 0.7}};
  const PixelBox box = SphereBox(cam, tool);
  ASSERT_LT(box.u0, box.u1);
  int inside = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d d = cam.RayDirection(u, v);
      const Eigen::Vector3d oc = cam.origin() - tool.center;
      const bool hits = std::pow(d.dot(oc), 2) - oc.squaredNorm() + tool.radius * tool.radius >= 0.0;
      if (!hits) continue;
      ++inside;
      EXPECT_TRUE(u >= box.u0 && u < box.u1 && v >= box.v0 && v < box.v1) << u << "," << v;
    }
  }
  EXPECT_GT(inside, 20);
  EXPECT_EQ(SphereBox(cam, {cam.pose * Eigen::Vector3d(0, 0, -1), 0.01, {}}).u1, 0) << "behind the camera";
}

double Ms(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

TEST(StereoSimRenderer, Timing) {
  const auto phantom = phantom::Phantom::Load(kPhantom);
  const ToolTip tool{{0.08, 0.05, 0.03}, 0.005, {0.75, 0.75, 0.78}};
  for (const auto& [w, h] : {std::pair{640, 384}, std::pair{1280, 768}}) {
    const auto t0 = std::chrono::steady_clock::now();
    StereoRenderer r(phantom, DefaultLeft(w, h), 0.12, DefaultScene(), {2.0, 1});
    const auto t1 = std::chrono::steady_clock::now();
    constexpr int kFrames = 10;
    std::size_t bytes = 0;
    for (int k = 0; k < kFrames; ++k) bytes += r.Render(static_cast<std::uint64_t>(k), tool).left->size();
    const auto t2 = std::chrono::steady_clock::now();
    EXPECT_EQ(bytes, static_cast<std::size_t>(kFrames * w * h * 3));
    std::cout << w << "x" << h << ": static ray cast (both cameras, once) " << Ms(t1 - t0) << " ms; per frame "
              << Ms(t2 - t1) / kFrames << " ms\n";
    RecordProperty("frame_ms_" + std::to_string(w), std::to_string(Ms(t2 - t1) / kFrames));
  }
}

// The per-frame noise and quantisation as first written (scalar, 64-bit sums, the noise term
// skipped when the spread is 0), to hold the vectorised renderer to the same bytes.
std::uint64_t ReferenceMix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::vector<std::uint8_t> ReferenceLevels(const View& view, const Noise& noise, std::uint64_t frame,
                                          std::uint64_t camera_index) {
  const std::uint64_t key = ReferenceMix(noise.seed ^ ReferenceMix(2 * frame + camera_index));
  const auto spread = static_cast<float>(noise.std_levels);
  std::vector<std::uint8_t> out(view.rgb.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::uint64_t h = ReferenceMix(key + i);
    const auto sum = static_cast<std::int64_t>(h & 0xffffU) + static_cast<std::int64_t>((h >> 16) & 0xffffU) +
                     static_cast<std::int64_t>((h >> 32) & 0xffffU) + static_cast<std::int64_t>(h >> 48);
    const float sample = static_cast<float>(sum - 2 * 65536) * (1.7320508f / 65536.0f);
    const float x = 255.0f * view.rgb[i] + (spread > 0.0f ? spread * sample : 0.0f);
    out[i] = static_cast<std::uint8_t>(std::clamp(x, 0.0f, 255.0f) + 0.5f);
  }
  return out;
}

TEST(StereoSimRenderer, TheVectorisedNoiseGivesTheScalarRenderersBytes) {
  const auto phantom = phantom::Phantom::Load(kPhantom);
  // 321 x 193: a channel count that is no multiple of any vector width, so the loop's tail runs too.
  for (const auto& [w, h] : {std::pair{321, 193}, std::pair{640, 384}}) {
    SceneOptions scene = DefaultScene();
    scene.supersample = 1;
    const View view = RenderStatic(phantom, DefaultLeft(w, h), scene);
    for (const double spread : {0.0, 2.0, 40.0}) {  // 40: many values clamp at 0 and 255
      const Noise noise{spread, 7};
      for (const std::uint64_t frame : {0ULL, 1ULL, 123456789ULL}) {
        std::vector<std::uint8_t> out;
        ComposeRgb(view, std::nullopt, scene.lighting, noise, frame, 1, out);
        ASSERT_EQ(out, ReferenceLevels(view, noise, frame, 1)) << w << "x" << h << " spread " << spread;
      }
    }
  }
}

TEST(StereoSimRenderer, RenderingAheadOnAWorkerGivesTheSameFramesInAnyOrder) {
  const auto phantom = phantom::Phantom::Load(kPhantom);
  SceneOptions scene = DefaultScene();
  scene.supersample = 1;
  StereoRenderer inline_renderer(phantom, DefaultLeft(160, 96), 0.12, scene, {2.0, 3}, false);
  StereoRenderer ahead(phantom, DefaultLeft(160, 96), 0.12, scene, {2.0, 3}, true);
  const ToolTip tool{{0.08, 0.05, 0.03}, 0.01, {0.75, 0.75, 0.78}};
  // In order (the worker's guess right), jumps and repeats (wrong), with and without the tool.
  std::vector<StereoFrame> kept;  // held, so that the pools must hand out other buffers
  int k = 0;
  for (const std::uint64_t frame : {0, 1, 2, 3, 7, 7, 4, 5, 0, 1}) {
    const std::optional<ToolTip> t = k++ % 3 == 2 ? std::nullopt : std::optional<ToolTip>(tool);
    const StereoFrame a = inline_renderer.Render(frame, t);
    const StereoFrame b = ahead.Render(frame, t);
    ASSERT_EQ(*a.left, *b.left) << "frame " << frame;
    ASSERT_EQ(*a.right, *b.right) << "frame " << frame;
    ASSERT_EQ(*a.depth, *b.depth) << "frame " << frame;
    kept.push_back(b);
  }
}

cv::Mat Bgr(const std::vector<std::uint8_t>& rgb, int w, int h) {
  const cv::Mat m(h, w, CV_8UC3, const_cast<std::uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

TEST(StereoSimRenderer, WritesSamplePngs) {
  const auto phantom = phantom::Phantom::Load(kPhantom);
  constexpr int kW = 1280;
  constexpr int kH = 768;
  StereoRenderer r(phantom, DefaultLeft(kW, kH), 0.12, DefaultScene(), {2.0, 1});
  const ToolTip tool{{0.08, 0.05, phantom.Height(0.08, 0.05) + 0.01}, 0.005, {0.75, 0.75, 0.78}};
  const StereoFrame f = r.Render(0, tool);
  const std::string dir = RSOI_TEST_OUTPUT_DIR;
  ASSERT_TRUE(cv::imwrite(dir + "/stereo_left.png", Bgr(*f.left, kW, kH)));
  ASSERT_TRUE(cv::imwrite(dir + "/stereo_right.png", Bgr(*f.right, kW, kH)));
  // The depth, scaled to 8 bits over its own range, and a crop of the phantom in both images.
  cv::Mat depth(kH, kW, CV_32FC1);
  std::memcpy(depth.data, f.depth->data(), f.depth->size());
  double lo = 0;
  double hi = 0;
  cv::minMaxLoc(depth, &lo, &hi);
  cv::Mat depth8;
  depth.convertTo(depth8, CV_8U, -255.0 / (hi - lo), 255.0 * hi / (hi - lo));
  ASSERT_TRUE(cv::imwrite(dir + "/stereo_depth.png", depth8));
  // The phantom's footprint, with a margin, in each image, side by side.
  const auto crop = [&](const Pinhole& cam, const std::vector<std::uint8_t>& rgb) {
    cv::Rect2d box;
    for (const auto& [x, y] :
         {std::pair{0.0, 0.0}, std::pair{0.14, 0.0}, std::pair{0.0, 0.12}, std::pair{0.14, 0.12}}) {
      const auto uv = cam.Project({x, y, 0.0});
      box |= cv::Rect2d((*uv)[0], (*uv)[1], 1, 1);
    }
    const cv::Rect roi =
        cv::Rect(box.tl() - cv::Point2d(30, 50), box.br() + cv::Point2d(30, 20)) & cv::Rect(0, 0, kW, kH);
    return cv::Mat(Bgr(rgb, kW, kH)(roi));
  };
  cv::Mat pair;
  cv::Mat right_crop;
  cv::resize(crop(r.right(), *f.right), right_crop, crop(r.left(), *f.left).size());
  cv::hconcat(crop(r.left(), *f.left), right_crop, pair);
  ASSERT_TRUE(cv::imwrite(dir + "/stereo_pair_crop.png", pair));
  std::cout << "wrote " << dir << "/stereo_{left,right,depth,pair_crop}.png; depth " << lo << " .. " << hi << " m\n";
}

}  // namespace
}  // namespace rsoi::stereo_camera_sim
