// Offline tissue-model validation: the whole validation (7 models fitted to each of 100 trials,
// self- and cross-validation) and the per-fit cost of one trial. Synthetic Hunt-Crossley trials of
// 2 s at 1 kHz (2,000 samples, about one testbed palpation), 0.003 N noise.
#include <benchmark/benchmark.h>

#include "rsoi/tissue/synthetic.hpp"
#include "rsoi/tissue/validation.hpp"

namespace {

using namespace rsoi::tissue;

Eigen::VectorXd Hc(double k_cm) {
  const Eigen::VectorXd cm = (Eigen::VectorXd(4) << 0.02, k_cm, 0.1 * k_cm, 1.5).finished();
  return ConvertParameters(ModelId::kHuntCrossley, cm, Units::kDissertation, Units::kSI);
}

std::vector<Trial> Trials(int n) {
  std::vector<Trial> trials;
  for (int i = 0; i < n; ++i) {
    const bool hard = i % 2 == 1;
    const SyntheticOptions o{.depth = 0.004 + 0.00002 * i, .seed = static_cast<std::uint64_t>(i + 1)};
    trials.push_back(SyntheticTrial(ModelId::kHuntCrossley, Hc(hard ? 9.5 : 5.0), o,
                                    hard ? Region::kHard : Region::kSoft, "trial_" + std::to_string(i)));
  }
  return trials;
}

void BM_ValidateTrials(benchmark::State& state) {
  const std::vector<Trial> trials = Trials(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    ValidationReport r = Validate(trials);
    benchmark::DoNotOptimize(r);
  }
  state.counters["trials"] = static_cast<double>(trials.size());
}
BENCHMARK(BM_ValidateTrials)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);

/// Hunt-Crossley on one trial from the default start (grid over n, then Levenberg-Marquardt).
void BM_FitHuntCrossley(benchmark::State& state) {
  const Trial t = Trials(1).front();
  int iterations = 0;
  for (auto _ : state) {
    FitResult r = FitHuntCrossley(t.samples);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["lm_iterations"] = iterations;
}
BENCHMARK(BM_FitHuntCrossley)->Unit(benchmark::kMicrosecond);

/// Levenberg-Marquardt alone, from the poor start of the unit test (0, 1 N/cm^3, 0, 3).
void BM_FitHuntCrossleyPoorStart(benchmark::State& state) {
  const Trial t = Trials(1).front();
  HuntCrossleyOptions o;
  const Eigen::VectorXd start = (Eigen::VectorXd(4) << 0.0, 1.0, 0.0, 3.0).finished();
  o.initial = ConvertParameters(ModelId::kHuntCrossley, start, Units::kDissertation, Units::kSI);
  int iterations = 0;
  for (auto _ : state) {
    FitResult r = FitHuntCrossley(t.samples, o);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["lm_iterations"] = iterations;
}
BENCHMARK(BM_FitHuntCrossleyPoorStart)->Unit(benchmark::kMicrosecond);

/// One linear fit (QR) per model 1-6 on one trial.
void BM_FitLinear(benchmark::State& state) {
  const Trial t = Trials(1).front();
  const auto model = static_cast<ModelId>(state.range(0));
  for (auto _ : state) {
    FitResult r = FitLinear(model, t.samples);
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel(std::string(Info(model).key));
}
BENCHMARK(BM_FitLinear)->DenseRange(1, 6)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
