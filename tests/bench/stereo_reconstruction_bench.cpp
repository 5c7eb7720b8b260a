// Stereo reconstruction frames/s at 1280 x 768 with 208 disparities (the default range [1, 200]
// rounded up to a multiple of 16), interpolation included, beside OpenCV's raw StereoBM on the
// same pair in the same run. Images: the Middlebury Aloe pair of opencv-doc resized to
// 1280 x 768 (disparities ~40-180 px, real holes), or a synthetic textured pair without it.
//
// BM_PipelineVsRawBM runs both on the same pair, alternating frame by frame, and reports the
// pipeline's frame rate over raw StereoBM's as `fps_ratio_to_raw_bm` (both timed in the same
// loop, so a load that changes during the run weighs on both alike).
//
//   build/tests/bench/rsoi_stereo_bench --benchmark_counters_tabular=true
//   build/tests/bench/rsoi_stereo_bench --benchmark_filter=PipelineVsRaw --benchmark_format=json
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rsoi/stereo/reconstruction.hpp"

namespace rsoi::stereo {
namespace {

const cv::Size kSize(1280, 768);

struct Pair {
  cv::Mat left, right, gray_left, gray_right;
};

const Pair& Images() {
  static const Pair pair = [] {
    Pair p;
    const std::filesystem::path dir = RSOI_OPENCV_DATA_DIR;
    cv::Mat l = cv::imread((dir / "aloeL.jpg").string(), cv::IMREAD_COLOR);
    cv::Mat r = cv::imread((dir / "aloeR.jpg").string(), cv::IMREAD_COLOR);
    if (l.empty() || r.empty()) {
      cv::Mat small(kSize.height / 2, kSize.width / 2 + 100, CV_8UC3);
      cv::RNG(1).fill(small, cv::RNG::UNIFORM, 0, 256);
      cv::Mat big;
      cv::resize(small, big, {}, 2.0, 2.0);
      l = big(cv::Rect(0, 0, kSize.width, kSize.height)).clone();
      r = big(cv::Rect(120, 0, kSize.width, kSize.height)).clone();
    }
    cv::resize(l, p.left, kSize, 0, 0, cv::INTER_AREA);
    cv::resize(r, p.right, kSize, 0, 0, cv::INTER_AREA);
    cv::cvtColor(p.left, p.left, cv::COLOR_BGR2RGB);
    cv::cvtColor(p.right, p.right, cv::COLOR_BGR2RGB);
    cv::cvtColor(p.left, p.gray_left, cv::COLOR_RGB2GRAY);
    cv::cvtColor(p.right, p.gray_right, cv::COLOR_RGB2GRAY);
    return p;
  }();
  return pair;
}

RectifiedCamera Camera() {
  msg::CameraInfo info;
  info.p = {985, 0, 639.5, 0, 0, 985, 383.5, 0, 0, 0, 1, 0};
  info.baseline_m = 0.12;
  return RectifiedCamera::FromCameraInfo(info);
}

void FramesPerSecond(benchmark::State& state) {
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["threads"] = cv::getNumThreads();
}

void BM_OpenCvStereoBMRaw(benchmark::State& state) {
  const Pair& p = Images();
  auto bm = cv::StereoBM::create(NumDisparities(1, 200), 13);
  bm->setMinDisparity(1);
  cv::Mat d;
  for (auto _ : state) {
    bm->compute(p.gray_left, p.gray_right, d);
    benchmark::DoNotOptimize(d.data);
  }
  FramesPerSecond(state);
}
BENCHMARK(BM_OpenCvStereoBMRaw)->Unit(benchmark::kMillisecond)->UseRealTime();

// The plugin's per-frame work from rgb8 images: grey, low-pass, padded BM, range check, hole
// interpolation, and the cloud (xyz, rgb, row, col). Arg 1: the ROI is the whole image; arg 0:
// the central quarter.
void BM_Reconstruction(benchmark::State& state, MatcherKind kind, bool interpolate) {
  const Pair& p = Images();
  ReconstructionOptions o;
  o.matcher.kind = kind;
  o.interpolate = interpolate;
  if (state.range(0) == 0) o.roi = {{320, 192}, {960, 192}, {960, 576}, {320, 576}};
  Reconstruction rec(o);
  const RectifiedCamera cam = Camera();
  cv::Mat d;
  msg::PointCloudData cloud;
  FrameStats s;
  for (auto _ : state) {
    s = rec.Process(p.left, p.right, cam, d, cloud);
    benchmark::DoNotOptimize(cloud.xyz.data());
  }
  FramesPerSecond(state);
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["filled"] = s.interpolated;
}
BENCHMARK_CAPTURE(BM_Reconstruction, bm, MatcherKind::kBlockMatching, true)
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Reconstruction, bm_no_interpolation, MatcherKind::kBlockMatching, false)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Reconstruction, sgbm, MatcherKind::kSemiGlobal, true)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// The whole pipeline over the whole image (ROI = image: padding, BM with the left-right check,
// speckle filter, hole interpolation, cloud) and raw cv::StereoBM, alternating; both from the
// same images, the pipeline from rgb8 as the plugin receives them, raw BM from grey.
// A second anchor, raw StereoBM without its uniqueness check (the pipeline's default, whose
// left-right check rejects the ambiguous matches instead), is timed in the same loop:
// `fps_ratio_to_raw_bm_without_uniqueness`.
void BM_PipelineVsRawBM(benchmark::State& state) {
  const Pair& p = Images();
  auto bm = cv::StereoBM::create(NumDisparities(1, 200), 13);
  bm->setMinDisparity(1);
  auto bm_no_uniqueness = cv::StereoBM::create(NumDisparities(1, 200), 13);
  bm_no_uniqueness->setMinDisparity(1);
  bm_no_uniqueness->setUniquenessRatio(0);
  Reconstruction rec{ReconstructionOptions{}};
  const RectifiedCamera cam = Camera();
  cv::Mat raw, d;
  msg::PointCloudData cloud;
  using Clock = std::chrono::steady_clock;
  Clock::duration raw_time{}, raw_no_uniqueness_time{}, pipeline_time{};
  int first = 0;  // which of the three runs first in this iteration: rotates
  for (auto _ : state) {
    for (int i = 0; i < 3; ++i) {
      const auto t0 = Clock::now();
      switch ((first + i) % 3) {
        case 0:
          bm->compute(p.gray_left, p.gray_right, raw);
          raw_time += Clock::now() - t0;
          break;
        case 1:
          bm_no_uniqueness->compute(p.gray_left, p.gray_right, raw);
          raw_no_uniqueness_time += Clock::now() - t0;
          break;
        default:
          rec.Process(p.left, p.right, cam, d, cloud);
          pipeline_time += Clock::now() - t0;
      }
    }
    first = (first + 1) % 3;
    benchmark::DoNotOptimize(cloud.xyz.data());
  }
  const double n = static_cast<double>(state.iterations());
  const double raw_s = std::chrono::duration<double>(raw_time).count();
  const double raw_nu_s = std::chrono::duration<double>(raw_no_uniqueness_time).count();
  const double pipeline_s = std::chrono::duration<double>(pipeline_time).count();
  state.counters["raw_bm_fps"] = n / raw_s;
  state.counters["raw_bm_without_uniqueness_fps"] = n / raw_nu_s;
  state.counters["pipeline_fps"] = n / pipeline_s;
  state.counters["fps_ratio_to_raw_bm"] = raw_s / pipeline_s;
  state.counters["fps_ratio_to_raw_bm_without_uniqueness"] = raw_nu_s / pipeline_s;
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["threads"] = cv::getNumThreads();
}
BENCHMARK(BM_PipelineVsRawBM)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// Where the time goes: single-threaded CPU time per stage (cv::setNumThreads(0), the calling
// thread's CPU clock), each stage the difference between two runs of the public API that differ
// by that stage only. All runs are interleaved round by round and each keeps its best of 15
// rounds, so a disturbance from other processes (caches, a shared core) weighs on none for
// long. Counters in ms.
double ThreadCpuMs(const std::function<void()>& f) {
  timespec t0{}, t1{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
  f();
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
  return static_cast<double>(t1.tv_sec - t0.tv_sec) * 1e3 + static_cast<double>(t1.tv_nsec - t0.tv_nsec) * 1e-6;
}

void BM_StageCpuTimes(benchmark::State& state) {
  const Pair& p = Images();
  const int threads = cv::getNumThreads();
  cv::setNumThreads(0);
  auto raw_bm = cv::StereoBM::create(NumDisparities(1, 200), 13);
  raw_bm->setMinDisparity(1);
  cv::Mat raw, d, blurred_left, blurred_right;
  cv::GaussianBlur(p.gray_left, blurred_left, {0, 0}, 1.0);
  cv::GaussianBlur(p.gray_right, blurred_right, {0, 0}, 1.0);
  // The matcher on the low-passed images, from bare BM to the pipeline's options.
  const auto matcher = [](int lr, int speckle, bool full_width, bool half_margin) {
    MatcherOptions o;
    o.lowpass_sigma = 0.0;
    o.disp12_max_diff = lr;
    o.speckle_window = speckle;
    o.full_width = full_width;
    o.half_resolution_margin = half_margin;
    return DisparityMatcher(o);
  };
  DisparityMatcher bm_no_margin = matcher(-1, 0, false, false), bm = matcher(-1, 0, true, false),
                   bm_halved = matcher(-1, 0, true, true), bm_lr = matcher(1, 0, true, false),
                   bm_lr_speckle = matcher(1, 100, true, false), full{MatcherOptions{}};
  MatcherOptions unique_options;
  unique_options.uniqueness_ratio = 10;  // the default before
  DisparityMatcher full_unique{unique_options};
  full.Compute(p.gray_left, p.gray_right, raw);
  HoleInterpolator interp(20);
  const cv::Mat mask(kSize, CV_8UC1, cv::Scalar(255));
  Reconstruction rec{ReconstructionOptions{}};
  const RectifiedCamera cam = Camera();
  msg::PointCloudData cloud;
  const std::vector<std::pair<const char*, std::function<void()>>> runs = {
      {"raw_bm", [&] { raw_bm->compute(p.gray_left, p.gray_right, d); }},
      {"bm_no_margin", [&] { bm_no_margin.Compute(blurred_left, blurred_right, d); }},
      {"bm", [&] { bm.Compute(blurred_left, blurred_right, d); }},
      {"bm_halved", [&] { bm_halved.Compute(blurred_left, blurred_right, d); }},
      {"bm_lr", [&] { bm_lr.Compute(blurred_left, blurred_right, d); }},
      {"bm_lr_speckle", [&] { bm_lr_speckle.Compute(blurred_left, blurred_right, d); }},
      {"matcher", [&] { full.Compute(p.gray_left, p.gray_right, d); }},
      {"matcher_unique", [&] { full_unique.Compute(p.gray_left, p.gray_right, d); }},
      {"fill",
       [&] {
         raw.copyTo(d);
         interp.Fill(d, mask);
       }},
      {"copy", [&] { raw.copyTo(d); }},
      {"whole", [&] { rec.Process(p.left, p.right, cam, d, cloud); }},
  };
  for (auto _ : state) {
    std::map<std::string, double> best;
    for (const auto& [name, f] : runs) best[name] = 1e30;
    for (int round = 0; round < 15; ++round) {
      for (const auto& [name, f] : runs) best[name] = std::min(best[name], ThreadCpuMs(f));
    }
    state.counters["raw_bm_ms"] = best["raw_bm"];
    state.counters["bm_without_margin_ms"] = best["bm_no_margin"];
    state.counters["bm_ms"] = best["bm"];
    state.counters["margin_ms"] = best["bm"] - best["bm_no_margin"];
    state.counters["margin_half_resolution_ms"] = best["bm_halved"] - best["bm_no_margin"];
    state.counters["uniqueness_check_ms"] = best["matcher_unique"] - best["matcher"];
    state.counters["lr_check_ms"] = best["bm_lr"] - best["bm"];
    state.counters["speckle_ms"] = best["bm_lr_speckle"] - best["bm_lr"];
    state.counters["lowpass_ms"] = best["matcher"] - best["bm_lr_speckle"];
    state.counters["interpolation_ms"] = best["fill"] - best["copy"];
    state.counters["grey_cloud_rest_ms"] = best["whole"] - best["matcher"] - (best["fill"] - best["copy"]);
    state.counters["pipeline_ms"] = best["whole"];
    state.counters["pipeline_over_raw_bm"] = best["whole"] / best["raw_bm"];
  }
  cv::setNumThreads(threads);
}
BENCHMARK(BM_StageCpuTimes)->Unit(benchmark::kMillisecond)->Iterations(1);

// The speckle filter on raw StereoBM's 1280 x 768 fixed-point disparities: arg 0 OpenCV's
// cv::filterSpeckles, arg 1 rsoi's SpeckleFilter (the same result).
void BM_SpeckleFilter(benchmark::State& state) {
  const Pair& p = Images();
  auto bm = cv::StereoBM::create(NumDisparities(1, 200), 13);
  bm->setMinDisparity(1);
  cv::Mat raw, d, buffer;
  bm->compute(p.gray_left, p.gray_right, raw);
  SpeckleFilter filter;
  for (auto _ : state) {
    state.PauseTiming();
    raw.copyTo(d);
    state.ResumeTiming();
    if (state.range(0) == 0) {
      cv::filterSpeckles(d, 0, 100, 32, buffer);
    } else {
      filter.Apply(d, 0, 100, 32);
    }
  }
}
BENCHMARK(BM_SpeckleFilter)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_HoleInterpolation(benchmark::State& state) {
  const Pair& p = Images();
  MatcherOptions mo;
  DisparityMatcher m(mo);
  cv::Mat raw, d;
  m.Compute(p.gray_left, p.gray_right, raw);
  const cv::Mat mask(kSize, CV_8UC1, cv::Scalar(255));
  HoleInterpolator interp(20);
  int filled = 0;
  for (auto _ : state) {
    state.PauseTiming();
    raw.copyTo(d);
    state.ResumeTiming();
    filled = interp.Fill(d, mask);
  }
  state.counters["filled"] = filled;
}
BENCHMARK(BM_HoleInterpolation)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace rsoi::stereo

BENCHMARK_MAIN();
