#include "renderer.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <thread>
#include <utility>

namespace rsoi::stereo_camera_sim {
namespace {

constexpr float kNoSurface = std::numeric_limits<float>::quiet_NaN();

// Inlined into every clone of Levels (GCC does not inline a default-target function into a
// target clone on its own, and a call per channel value would cost more than the work).
#if defined(__GNUC__)
#define RSOI_NOISE_INLINE [[gnu::always_inline]] inline
#else
#define RSOI_NOISE_INLINE inline
#endif

RSOI_NOISE_INLINE std::uint64_t Mix(std::uint64_t z) {  // splitmix64
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Unit-variance, zero-mean noise from one hash: four 16-bit uniforms summed (Irwin-Hall). The
// sum fits in 32 bits, so it is added there (the same value as in 64, and it vectorises).
RSOI_NOISE_INLINE float NoiseSample(std::uint64_t h) {
  constexpr float kScale = 1.7320508f / 65536.0f;  // sqrt(3): the sum of 4 U(0, 1) has variance 1/3
  const auto sum = static_cast<std::int32_t>(h & 0xffffU) + static_cast<std::int32_t>((h >> 16) & 0xffffU) +
                   static_cast<std::int32_t>((h >> 32) & 0xffffU) + static_cast<std::int32_t>(h >> 48);
  return static_cast<float>(sum - 2 * 65536) * kScale;
}

// Grey level of channel value i (of the frame keyed `key`) whose linear colour is c.
RSOI_NOISE_INLINE std::uint8_t Level(std::uint64_t key, float spread, std::size_t i, float c) {
  const float x = 255.0f * c + spread * NoiseSample(Mix(key + i));
  return static_cast<std::uint8_t>(std::clamp(x, 0.0f, 255.0f) + 0.5f);  // < 256
}

// Level() over a whole image: 3 x width x height hashes a frame, the camera's per-frame cost. On
// x86-64 it is also compiled for AVX2 and AVX-512 (picked at load time), where the loop
// vectorises (8 lanes of 64-bit multiplies with AVX-512); every version gives the same bytes:
// the arithmetic is integer, then IEEE float multiplies and adds in the same order, and this
// file is compiled with -ffp-contract=off so that no version fuses them (CMakeLists.txt). Not
// under a sanitizer: the clones' resolver runs before the sanitizer's runtime is up (a TSan
// build crashed at load).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(__SANITIZE_THREAD__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void Levels(const float* __restrict linear, std::size_t count, std::uint64_t key, float spread,
            std::uint8_t* __restrict out) {
  for (std::size_t i = 0; i < count; ++i) out[i] = Level(key, spread, i, linear[i]);
}

// Smooth value noise in [0, 1] with unit lattice spacing (the table's cloth texture).
double ValueNoise(double x, double y, std::uint64_t layer) {
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const auto i = static_cast<std::uint64_t>(static_cast<std::int64_t>(fx));
  const auto j = static_cast<std::uint64_t>(static_cast<std::int64_t>(fy));
  const auto corner = [&](std::uint64_t di, std::uint64_t dj) {
    return static_cast<double>(Mix(Mix(layer ^ Mix(i + di)) ^ (j + dj)) >> 11) * (1.0 / 9007199254740992.0);
  };
  const double u = (x - fx) * (x - fx) * (3.0 - 2.0 * (x - fx));
  const double v = (y - fy) * (y - fy) * (3.0 - 2.0 * (y - fy));
  return (corner(0, 0) * (1 - u) + corner(1, 0) * u) * (1 - v) + (corner(0, 1) * (1 - u) + corner(1, 1) * u) * v;
}

Eigen::Vector3d TableAlbedo(const Eigen::Vector3d& base, double x, double y) {
  const double n = 0.5 * ValueNoise(x / 0.008, y / 0.008, 1) + 0.3 * ValueNoise(x / 0.003, y / 0.003, 2) +
                   0.2 * ValueNoise(x / 0.0012, y / 0.0012, 3);
  return (base * (0.6 + 0.8 * n)).cwiseMin(1.0);
}

// First hit t > 0 of the ray on the sphere, or nullopt.
std::optional<double> HitSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const ToolTip& s) {
  const Eigen::Vector3d oc = o - s.center;
  const double b = d.dot(oc);
  const double disc = b * b - (oc.squaredNorm() - s.radius * s.radius);
  if (disc < 0.0) return std::nullopt;
  const double t = -b - std::sqrt(disc);
  if (t <= 0.0) return std::nullopt;
  return t;
}

struct ToolPixel {
  float depth;
  Eigen::Vector3d rgb;
};

// The tool tip as seen through pixel (u, v), when it is nearer than `surface_depth`.
std::optional<ToolPixel> ToolAt(const Pinhole& cam, const ToolTip& tool, const Lighting& lighting, int u, int v,
                                float surface_depth) {
  const Eigen::Vector3d d = cam.RayDirection(u, v);
  const auto t = HitSphere(cam.origin(), d, tool);
  if (!t) return std::nullopt;
  const auto depth = static_cast<float>(*t * d.dot(cam.Axis()));
  if (!std::isnan(surface_depth) && depth >= surface_depth) return std::nullopt;
  const Eigen::Vector3d normal = (cam.origin() + *t * d - tool.center) / tool.radius;
  return ToolPixel{depth, lighting.Shade(tool.rgb, normal)};
}

PixelBox BoxOf(const Pinhole& cam, const std::optional<ToolTip>& tool) {
  return tool ? SphereBox(cam, *tool) : PixelBox{};
}

struct Sample {
  double t;  ///< along the unit ray; NaN when it meets nothing
  Eigen::Vector3d rgb;
};

// The first surface (phantom or table) along the unit ray o + t d, shaded unless `shade` is
// false (then rgb is left zero: the pixel-centre ray of a supersampled pixel only gives depth).
Sample Cast(const phantom::Phantom& phantom, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
            const SceneOptions& options, bool shade = true) {
  double t_far = options.max_range_m;
  const bool sees_table = options.table && o.z() > 0.0 && d.z() < 0.0 && -o.z() / d.z() < t_far;
  if (sees_table) t_far = -o.z() / d.z();
  const auto t_phantom = phantom.Intersect(o, d, t_far);
  if (!t_phantom && !sees_table) return {std::numeric_limits<double>::quiet_NaN(), options.background_rgb};
  const double t = t_phantom ? *t_phantom : t_far;
  if (!shade) return {t, Eigen::Vector3d::Zero()};
  const Eigen::Vector3d p = o + t * d;
  const bool on_phantom = t_phantom && phantom.InFootprint(p.x(), p.y());
  const Eigen::Vector3d albedo =
      on_phantom ? phantom.Albedo(p.x(), p.y()) : TableAlbedo(options.table_rgb, p.x(), p.y());
  const Eigen::Vector3d normal = on_phantom ? phantom.Normal(p.x(), p.y()) : Eigen::Vector3d::UnitZ();
  return {t, options.lighting.Shade(albedo, normal)};
}

}  // namespace

View RenderStatic(const phantom::Phantom& phantom, const Pinhole& camera, const SceneOptions& options) {
  View view;
  view.camera = camera;
  const auto n = static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height);
  view.rgb.assign(3 * n, 0.0f);
  view.depth.assign(n, kNoSurface);
  const Eigen::Vector3d o = camera.origin();
  const Eigen::Vector3d axis = camera.Axis();
  const int s = std::max(1, options.supersample);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      // Depth along the ray through the pixel centre; colour averaged over an s x s grid.
      const Eigen::Vector3d d = camera.RayDirection(u, v);
      const Sample centre = Cast(phantom, o, d, options, s == 1);
      Eigen::Vector3d rgb = centre.rgb;
      if (s > 1) {
        rgb.setZero();
        for (int j = 0; j < s; ++j) {
          for (int i = 0; i < s; ++i) {
            const double du = (i + 0.5) / s - 0.5;
            const double dv = (j + 0.5) / s - 0.5;
            rgb += Cast(phantom, o, camera.RayDirection(u + du, v + dv), options).rgb;
          }
        }
        rgb /= static_cast<double>(s * s);
      }
      const std::size_t k =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(camera.width) + static_cast<std::size_t>(u);
      view.depth[k] = std::isnan(centre.t) ? kNoSurface : static_cast<float>(centre.t * d.dot(axis));
      for (int c = 0; c < 3; ++c) view.rgb[3 * k + static_cast<std::size_t>(c)] = static_cast<float>(rgb[c]);
    }
  }
  return view;
}

PixelBox SphereBox(const Pinhole& camera, const ToolTip& tool) {
  const Eigen::Vector3d c = camera.pose.inverse() * tool.center;
  const double r = tool.radius;
  if (c.z() + r <= 0.0) return {};
  if (c.z() - r <= 1e-6) return {0, camera.width, 0, camera.height};  // the camera is in or at the sphere
  // The projection of the camera-aligned cube around the sphere bounds the sphere's image.
  double u_lo = std::numeric_limits<double>::infinity();
  double v_lo = u_lo;
  double u_hi = -u_lo;
  double v_hi = -u_lo;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p = c + r * Eigen::Vector3d(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
    const double u = camera.fx * p.x() / p.z() + camera.cx;
    const double v = camera.fy * p.y() / p.z() + camera.cy;
    u_lo = std::min(u_lo, u);
    u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v);
    v_hi = std::max(v_hi, v);
  }
  const auto clip = [](double x, int size) { return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(size))); };
  PixelBox box{clip(std::floor(u_lo), camera.width), clip(std::ceil(u_hi) + 1, camera.width),
               clip(std::floor(v_lo), camera.height), clip(std::ceil(v_hi) + 1, camera.height)};
  if (box.u0 >= box.u1 || box.v0 >= box.v1) return {};
  return box;
}

void ComposeBackground(const View& view, const Noise& noise, std::uint64_t frame, std::uint64_t camera_index,
                       std::vector<std::uint8_t>& out) {
  const std::uint64_t key = Mix(noise.seed ^ Mix(2 * frame + camera_index));
  // spread 0 multiplies finite noise: 255 c + (+-0) is 255 c, so one formula serves both.
  const auto spread = static_cast<float>(std::max(0.0, noise.std_levels));
  out.resize(view.rgb.size());
  Levels(view.rgb.data(), out.size(), key, spread, out.data());
}

void DrawTool(const View& view, const ToolTip& tool, const Lighting& lighting, const Noise& noise, std::uint64_t frame,
              std::uint64_t camera_index, std::vector<std::uint8_t>& out) {
  const std::uint64_t key = Mix(noise.seed ^ Mix(2 * frame + camera_index));
  const auto spread = static_cast<float>(std::max(0.0, noise.std_levels));
  const Pinhole& cam = view.camera;
  const PixelBox box = SphereBox(cam, tool);
  for (int v = box.v0; v < box.v1; ++v) {
    for (int u = box.u0; u < box.u1; ++u) {
      const std::size_t k =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(cam.width) + static_cast<std::size_t>(u);
      const auto hit = ToolAt(cam, tool, lighting, u, v, view.depth[k]);
      if (!hit) continue;
      for (std::size_t c = 0; c < 3; ++c) {
        out[3 * k + c] = Level(key, spread, 3 * k + c, static_cast<float>(hit->rgb[static_cast<Eigen::Index>(c)]));
      }
    }
  }
}

void ComposeRgb(const View& view, const std::optional<ToolTip>& tool, const Lighting& lighting, const Noise& noise,
                std::uint64_t frame, std::uint64_t camera_index, std::vector<std::uint8_t>& out) {
  ComposeBackground(view, noise, frame, camera_index, out);
  if (tool) DrawTool(view, *tool, lighting, noise, frame, camera_index, out);
}

void ComposeDepth(const View& view, const std::optional<ToolTip>& tool, std::vector<std::uint8_t>& out) {
  out.resize(view.depth.size() * sizeof(float));
  std::memcpy(out.data(), view.depth.data(), out.size());
  const Pinhole& cam = view.camera;
  const PixelBox box = BoxOf(cam, tool);
  const Lighting unused;
  for (int v = box.v0; v < box.v1; ++v) {
    for (int u = box.u0; u < box.u1; ++u) {
      const std::size_t k =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(cam.width) + static_cast<std::size_t>(u);
      if (const auto hit = ToolAt(cam, *tool, unused, u, v, view.depth[k])) {
        std::memcpy(out.data() + k * sizeof(float), &hit->depth, sizeof(float));
      }
    }
  }
}

std::shared_ptr<std::vector<std::uint8_t>> BufferPool::Take() {
  for (const auto& b : buffers_) {
    if (b.use_count() == 1) {
      // The last other holder released it (an acq_rel decrement): its reads happen before our writes.
      std::atomic_thread_fence(std::memory_order_acquire);
      return b;
    }
  }
  auto fresh = std::make_shared<std::vector<std::uint8_t>>();
  if (buffers_.size() < kMaxKept) buffers_.push_back(fresh);
  return fresh;
}

namespace {

// Both cameras' static scenes, the right one on a second thread (the phantom is read only).
std::pair<View, View> RenderBoth(const phantom::Phantom& phantom, const Pinhole& left, double baseline_m,
                                 const SceneOptions& options) {
  View right;
  std::exception_ptr failed;
  std::thread thread([&] {
    try {
      right = RenderStatic(phantom, RightOf(left, baseline_m), options);
    } catch (...) {
      failed = std::current_exception();
    }
  });
  View l;
  try {
    l = RenderStatic(phantom, left, options);
  } catch (...) {
    thread.join();
    throw;
  }
  thread.join();
  if (failed) std::rethrow_exception(failed);
  return {std::move(l), std::move(right)};
}

}  // namespace

StereoRenderer::StereoRenderer(const phantom::Phantom& phantom, const Pinhole& left, double baseline_m,
                               SceneOptions options, Noise noise, bool render_ahead)
    : baseline_m_(baseline_m), options_(std::move(options)), noise_(noise), render_ahead_(render_ahead) {
  auto views = RenderBoth(phantom, left, baseline_m_, options_);
  left_ = std::move(views.first);
  right_ = std::move(views.second);
  if (render_ahead_) worker_ = std::thread([this] { WorkerLoop(); });
}

StereoRenderer::~StereoRenderer() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void StereoRenderer::WorkerLoop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || (job_ && !done_); });
    if (stop_) return;
    const std::uint64_t frame = job_frame_;
    std::vector<std::uint8_t>& left = *job_left_;
    std::vector<std::uint8_t>& right = *job_right_;
    lock.unlock();
    ComposeBackground(left_, noise_, frame, 0, left);
    ComposeBackground(right_, noise_, frame, 1, right);
    lock.lock();
    done_ = true;
    cv_.notify_all();
  }
}

void StereoRenderer::TakeBackgrounds(std::uint64_t frame, Buffer& left, Buffer& right) {
  if (render_ahead_) {
    std::unique_lock lock(mutex_);
    if (job_) {
      cv_.wait(lock, [this] { return done_; });  // also for a frame not asked for: its buffers are in use
      job_ = false;
      if (job_frame_ == frame) {
        left = std::move(job_left_);
        right = std::move(job_right_);
        return;
      }
      job_left_.reset();
      job_right_.reset();
    }
  }
  left = rgb_pool_.Take();
  ComposeBackground(left_, noise_, frame, 0, *left);
  right = rgb_pool_.Take();
  ComposeBackground(right_, noise_, frame, 1, *right);
}

StereoFrame StereoRenderer::Render(std::uint64_t frame, const std::optional<ToolTip>& tool) {
  Buffer left;
  Buffer right;
  TakeBackgrounds(frame, left, right);
  if (tool) {
    DrawTool(left_, *tool, options_.lighting, noise_, frame, 0, *left);
    DrawTool(right_, *tool, options_.lighting, noise_, frame, 1, *right);
  }
  auto depth = depth_pool_.Take();
  ComposeDepth(left_, tool, *depth);
  if (render_ahead_) {
    Buffer next_left = rgb_pool_.Take();
    Buffer next_right = rgb_pool_.Take();
    {
      std::lock_guard lock(mutex_);
      job_ = true;
      done_ = false;
      job_frame_ = frame + 1;
      job_left_ = std::move(next_left);
      job_right_ = std::move(next_right);
    }
    cv_.notify_all();
  }
  return {std::move(left), std::move(right), std::move(depth)};
}

}  // namespace rsoi::stereo_camera_sim
