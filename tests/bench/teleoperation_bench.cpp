// Per-tick cost of the teleoperation controllers' law (libraries/teleoperation TeleopLaw, what
// transparent_3ch and model_based compute each tick, without the port reads and writes that
// rsoi_bench's port hop measures), with Controller II's Hunt-Crossley linearisation of a
// TissueEstimate; and the analysis cost of one (alpha, beta) grid point of rsoi-teleop-analysis.
// Reports allocations per tick as a counter (expected 0).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include <rsoi/teleoperation/analysis.hpp>
#include <rsoi/teleoperation/controller_component.hpp>
#include <rsoi/teleoperation/discrete.hpp>

#include "alloc_counter.hpp"

namespace rsoi::bench {
namespace {

using teleoperation::ControllerKind;

// A palpation-like motion: 1 Hz, 5 mm, slave 1 ms behind, tissue force on the tool.
std::vector<teleoperation::LawInput> Inputs() {
  std::vector<teleoperation::LawInput> in(1000);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const double t = 1e-3 * static_cast<double>(i), w = 2 * M_PI;
    in[i].master_position = {0.0, 0.0, -0.005 * std::sin(w * t)};
    in[i].master_velocity = {0.0, 0.0, -0.005 * w * std::cos(w * t)};
    in[i].slave_position = {0.0, 0.0, -0.005 * std::sin(w * (t - 1e-3))};
    in[i].slave_velocity = {0.0, 0.0, -0.005 * w * std::cos(w * (t - 1e-3))};
    in[i].tool_force = {0.0, 0.0, std::max(0.0, -530.0 * in[i].slave_position.z())};
    in[i].env_stiffness_n_per_m = 477.0;
  }
  return in;
}

void Law(benchmark::State& state, ControllerKind kind, bool hunt_crossley) {
  teleoperation::LawSettings s;
  s.kind = kind;
  s.alpha = 0.9;
  s.beta = 1.0;
  s.gamma = 0.03;
  s.acceleration_filter_s = 0.005;
  if (kind == ControllerKind::kII) s.master_damping = {2.0, 1.0};  // model_based's defaults: one sqrt a tick
  teleoperation::TeleopLaw law;
  law.Configure(s, 0.001);
  auto inputs = Inputs();
  law.Reset(inputs[0]);
  msg::TissueEstimate e;
  e.model = "hunt_crossley";
  e.parameter_names = {"a0", "k", "lambda", "n", "x0"};
  e.parameters = {0.0, 5000.0, 50000.0, 1.5, 0.0004};
  e.in_contact = true;
  std::size_t i = 0;
  const std::uint64_t allocs0 = AllocationCount();
  for (auto _ : state) {
    teleoperation::LawInput& in = inputs[i];
    if (hunt_crossley) {
      const auto z = teleoperation::FromTissueEstimate(e, in.slave_position, in.axis);
      in.env_stiffness_n_per_m = z.stiffness_n_per_m;
      in.env_damping_ns_per_m = z.damping_ns_per_m;
    }
    benchmark::DoNotOptimize(law.Step(in));
    if (++i == inputs.size()) i = 0;
  }
  state.counters["allocs_per_tick"] =
      benchmark::Counter(static_cast<double>(AllocationCount() - allocs0) / static_cast<double>(state.iterations()));
}

void BM_ControllerI_Tick(benchmark::State& state) { Law(state, ControllerKind::kI, false); }
void BM_ControllerII_Tick(benchmark::State& state) { Law(state, ControllerKind::kII, false); }
void BM_ControllerII_TickHuntCrossleyEstimate(benchmark::State& state) { Law(state, ControllerKind::kII, true); }

// One grid point of the sweep: two Routh-Hurwitz tests, radius and margins on 1500
// frequencies, two averaged tracking errors on 60.
void BM_AnalysisGridPoint(benchmark::State& state) {
  teleoperation::SweepSettings s;
  s.kind = state.range(0) == 1 ? ControllerKind::kI : ControllerKind::kII;
  const teleoperation::Estimates e{0.9, 1.0, 0.9, 0.03};
  for (auto _ : state) benchmark::DoNotOptimize(teleoperation::Analyse(s.plant, e, s));
}

BENCHMARK(BM_ControllerI_Tick);
BENCHMARK(BM_ControllerII_Tick);
BENCHMARK(BM_ControllerII_TickHuntCrossleyEstimate);
BENCHMARK(BM_AnalysisGridPoint)->Arg(1)->Arg(2);

}  // namespace
}  // namespace rsoi::bench

BENCHMARK_MAIN();
