// Render time of the stiffness overlay at the dissertation's display size, 1280 x 768 (target:
// >= 300 frames/s on one core, ten times its 30 Hz). A timing program, not a test.
//
//   build/tests/bench/rsoi_overlay_bench
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <rsoi/stiffness_map/stiffness_map.hpp>

namespace {

namespace sm = rsoi::stiffness_map;

// `n` palpations on a raster covering about the phantom's image footprint at 1280 x 768
// (~300 x 200 px), circles of the 10 mm disc at 0.63 m with f = 985 px (r = 7.8 px).
sm::Accumulator Raster(int n, double radius_px) {
  sm::Accumulator acc(1280, 768, 1e-3);
  const int cols = 13;
  for (int i = 0; i < n; ++i) {
    const double x = 490 + 24.0 * (i % cols);
    const double y = 300 + 22.0 * (i / cols);
    acc.Add({x, y, sm::SigmaForRadius(radius_px), 5000.0 + 4500.0 * ((i * 37) % 100) / 100.0});
  }
  return acc;
}

void BM_OverlayOneImage(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const sm::Accumulator acc = Raster(n, 7.8);
  cv::Mat video(768, 1280, CV_8UC3);
  cv::randu(video, 0, 256);
  sm::Style style;
  sm::Scratch scratch;
  cv::Mat out(768, 1280, CV_8UC3);
  const sm::Splat live{700, 350, sm::SigmaForRadius(7.8), 9000};
  for (auto _ : state) {
    sm::Composite(video, acc, live, style, scratch, out);
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OverlayOneImage)->Arg(0)->Arg(117)->Arg(400)->Unit(benchmark::kMicrosecond);

void BM_OverlayStereoPair(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const sm::Accumulator left = Raster(n, 7.8);
  const sm::Accumulator right = Raster(n, 7.8);
  cv::Mat video(768, 1280, CV_8UC3);
  cv::randu(video, 0, 256);
  sm::Style style;
  sm::Scratch scratch;
  cv::Mat out_l(768, 1280, CV_8UC3);
  cv::Mat out_r(768, 1280, CV_8UC3);
  for (auto _ : state) {
    sm::Composite(video, left, std::nullopt, style, scratch, out_l);
    sm::Composite(video, right, std::nullopt, style, scratch, out_r);
    benchmark::DoNotOptimize(out_l.data);
    benchmark::DoNotOptimize(out_r.data);
  }
  state.counters["pairs_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OverlayStereoPair)->Arg(117)->Unit(benchmark::kMicrosecond);

// Adding one released palpation to an image accumulator (done once per palpation, not per frame).
void BM_AddCircle(benchmark::State& state) {
  sm::Accumulator acc(1280, 768, 1e-3);
  for (auto _ : state) {
    acc.Add({640.3, 384.7, sm::SigmaForRadius(7.8), 7000});
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_AddCircle)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
