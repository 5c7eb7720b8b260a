// Per-update cost of each online tissue estimator (libraries/estimation), on a palpation-like
// signal (x = 2 mm + 1 mm sin(2 pi 2 t), Hunt-Crossley force with 3 mN noise) cycled through
// 1000 precomputed samples. Reports allocations per update as a counter (expected 0).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include <rsoi/estimation/adaptive_identification.hpp>
#include <rsoi/estimation/hunt_crossley_rls.hpp>
#include <rsoi/estimation/kelvin_voigt_rls.hpp>
#include <rsoi/estimation/multi_estimator.hpp>

#include "alloc_counter.hpp"

namespace rsoi::bench {
namespace {

std::vector<estimation::Indentation> Samples() {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::vector<estimation::Indentation> s(1000);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double t = 1e-3 * static_cast<double>(i);
    s[i].x = 0.002 + 0.001 * std::sin(4 * M_PI * t);
    s[i].xdot = 0.001 * 4 * M_PI * std::cos(4 * M_PI * t);
    s[i].f = std::pow(s[i].x + 0.0004, 1.5) * (5000.0 + 50000.0 * s[i].xdot) + noise(rng);
    s[i].f_onset = 0.045;
    s[i].xdot_onset = 0.01;
  }
  return s;
}

template <class Model>
void Run(benchmark::State& state, Model& model) {
  const auto samples = Samples();
  std::size_t i = 0;
  const std::uint64_t allocs0 = AllocationCount();
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.Update(samples[i]));
    if (++i == samples.size()) i = 0;
  }
  state.counters["allocs_per_update"] =
      benchmark::Counter(static_cast<double>(AllocationCount() - allocs0) / static_cast<double>(state.iterations()));
}

void BM_HuntCrossleyRls(benchmark::State& state) {
  estimation::HuntCrossleyRls m;
  m.Configure({});
  Run(state, m);
}
void BM_KelvinVoigtRls(benchmark::State& state) {
  estimation::KelvinVoigtRls m;
  m.Configure({});
  Run(state, m);
}
void BM_AdaptiveIdentification(benchmark::State& state) {
  estimation::AdaptiveIdentification m;
  m.Configure({});
  Run(state, m);
}
/// range(0): stiffness candidates (x 41 damping candidates); 193 is the dissertation's 7,913.
void BM_MultiEstimator(benchmark::State& state) {
  estimation::MultiEstimatorSettings s;
  s.stiffness.count = static_cast<int>(state.range(0));
  estimation::MultiEstimator m;
  m.Configure(s);
  state.SetLabel(std::to_string(m.candidates()) + " candidates");
  Run(state, m);
}

BENCHMARK(BM_HuntCrossleyRls);
BENCHMARK(BM_KelvinVoigtRls);
BENCHMARK(BM_AdaptiveIdentification);
BENCHMARK(BM_MultiEstimator)->Arg(193)->Arg(25);

}  // namespace
}  // namespace rsoi::bench

BENCHMARK_MAIN();
