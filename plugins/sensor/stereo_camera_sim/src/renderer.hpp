#pragma once
/// @file
/// Ray-cast rendering of the tissue phantom (and the table under it) from a rectified stereo
/// pair, with the tool tip drawn as a sphere and seeded per-pixel noise.
///
/// The phantom and the cameras do not move, so the static scene is ray cast once per camera
/// (RenderStatic, at configure time, the two cameras on two threads); a frame
/// (StereoRenderer::Render) only composites the tool tip into the pixels its sphere can cover,
/// adds noise and quantises to rgb8. The noisy background of a frame depends on nothing but its
/// number, so with `render_ahead` a worker thread makes frame k + 1's while the rest of the
/// deployment runs, and Render only draws the tool into it: the same bytes, sooner.

#include <algorithm>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include <rsoi/phantom/phantom.hpp>

#include "rsoi/camera_sim/pinhole.hpp"

namespace rsoi::stereo_camera_sim {

using camera_sim::Pinhole;
using camera_sim::RightOf;

/// Lambert shading with an ambient term under one directional white light.
struct Lighting {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< unit, towards the light, phantom frame
  double ambient = 0.3;
  double diffuse = 0.7;

  Eigen::Vector3d Shade(const Eigen::Vector3d& albedo, const Eigen::Vector3d& normal) const {
    return albedo * (ambient + diffuse * std::max(0.0, normal.dot(direction)));
  }
};

struct SceneOptions {
  bool table = true;  ///< draw the base plane z = 0 around the phantom
  Eigen::Vector3d table_rgb = Eigen::Vector3d(0.25, 0.42, 0.5);
  Eigen::Vector3d background_rgb = Eigen::Vector3d::Zero();  ///< where a ray meets nothing
  double max_range_m = 5.0;
  int supersample = 2;  ///< s x s colour samples per pixel (depth: the pixel centre only)
  Lighting lighting;
};

/// The tool tip: a sphere in the phantom frame.
struct ToolTip {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.005;
  Eigen::Vector3d rgb = Eigen::Vector3d(0.75, 0.75, 0.78);
};

/// The static scene as one camera sees it.
struct View {
  Pinhole camera;
  std::vector<float> rgb;    ///< 3 per pixel, row-major, linear shaded colour in [0, 1]
  std::vector<float> depth;  ///< per pixel, m along the optical axis; NaN where no surface
};

/// Ray casts the phantom (and the table, if enabled) through every pixel centre of `camera`.
View RenderStatic(const phantom::Phantom& phantom, const Pinhole& camera, const SceneOptions& options);

/// Per-pixel, per-channel noise: approximately Gaussian (sum of four uniforms), std in grey
/// levels of 255, a pure function of (seed, frame, camera, pixel, channel).
struct Noise {
  double std_levels = 0.0;
  std::uint64_t seed = 0;
};

/// Writes into `out` (resized to 3 bytes a pixel) the rgb8 image of `view` with `tool`
/// composited and noise added; stride 3 * width.
void ComposeRgb(const View& view, const std::optional<ToolTip>& tool, const Lighting& lighting, const Noise& noise,
                std::uint64_t frame, std::uint64_t camera_index, std::vector<std::uint8_t>& out);

/// Writes into `out` (resized to 3 bytes a pixel) the rgb8 image of `view` with noise added and
/// no tool: the part of a frame that does not depend on the scene's moving parts.
void ComposeBackground(const View& view, const Noise& noise, std::uint64_t frame, std::uint64_t camera_index,
                       std::vector<std::uint8_t>& out);

/// Draws `tool` into `out`, an rgb8 image of `view` made by ComposeBackground for the same frame
/// and camera: ComposeBackground then DrawTool gives ComposeRgb's bytes.
void DrawTool(const View& view, const ToolTip& tool, const Lighting& lighting, const Noise& noise, std::uint64_t frame,
              std::uint64_t camera_index, std::vector<std::uint8_t>& out);

/// Writes into `out` (resized to 4 bytes a pixel) `view`'s depth with `tool` composited: 32FC1,
/// stride 4 * width, native byte order.
void ComposeDepth(const View& view, const std::optional<ToolTip>& tool, std::vector<std::uint8_t>& out);

/// Frame buffers handed out as shared, immutable data and reused once every other holder has
/// released them, so that a steady stream of frames does not fault in fresh pages each time.
class BufferPool {
 public:
  /// A buffer nobody else holds (one of the pool's, or a new one).
  std::shared_ptr<std::vector<std::uint8_t>> Take();

 private:
  static constexpr std::size_t kMaxKept = 12;  // a frame, the next one ahead, a queue of 4
  std::vector<std::shared_ptr<std::vector<std::uint8_t>>> buffers_;
};

/// Pixels [u0, u1) x [v0, v1) that can show the sphere; empty (u0 == u1) if none can.
struct PixelBox {
  int u0 = 0;
  int u1 = 0;
  int v0 = 0;
  int v1 = 0;
};
PixelBox SphereBox(const Pinhole& camera, const ToolTip& tool);

/// One rendered stereo frame; the buffers are shared, immutable once made.
struct StereoFrame {
  std::shared_ptr<const std::vector<std::uint8_t>> left;
  std::shared_ptr<const std::vector<std::uint8_t>> right;
  std::shared_ptr<const std::vector<std::uint8_t>> depth;  ///< left camera
};

class StereoRenderer {
 public:
  /// Ray casts the static scene for both cameras (the expensive part, one thread per camera).
  /// `render_ahead`: after each frame a worker thread makes the next frame's background.
  StereoRenderer(const phantom::Phantom& phantom, const Pinhole& left, double baseline_m, SceneOptions options,
                 Noise noise, bool render_ahead = false);
  ~StereoRenderer();
  StereoRenderer(const StereoRenderer&) = delete;
  StereoRenderer& operator=(const StereoRenderer&) = delete;

  /// Frame number `frame` (it keys the noise), with the tool tip if given. The same bytes with
  /// or without render_ahead, whatever frame numbers are asked for in whatever order.
  StereoFrame Render(std::uint64_t frame, const std::optional<ToolTip>& tool);

  const Pinhole& left() const { return left_.camera; }
  const Pinhole& right() const { return right_.camera; }
  double baseline() const { return baseline_m_; }

 private:
  using Buffer = std::shared_ptr<std::vector<std::uint8_t>>;
  void WorkerLoop();
  // The backgrounds of `frame`: the worker's if it was making that frame (waiting for it),
  // else made here.
  void TakeBackgrounds(std::uint64_t frame, Buffer& left, Buffer& right);

  View left_;
  View right_;
  double baseline_m_;
  SceneOptions options_;
  Noise noise_;
  BufferPool rgb_pool_;
  BufferPool depth_pool_;

  // The worker and its one job, under mutex_: the frame, its two buffers, done or not.
  bool render_ahead_ = false;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::thread worker_;
  bool stop_ = false;
  bool job_ = false;  ///< a job was handed over (and its buffers are the worker's until done_)
  bool done_ = false;
  std::uint64_t job_frame_ = 0;
  Buffer job_left_;
  Buffer job_right_;
};

}  // namespace rsoi::stereo_camera_sim
