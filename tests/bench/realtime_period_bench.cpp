// Real-clock soak: one test_relay instance at 1 kHz under "clock": "real" for N seconds
// (argv[1], default 10), then the rate group's wake latency (tick start minus its release time)
// and deadline misses from Deployment::Summary().
//
// Summary() reports the wake-latency histogram as count/p50/p99/max/mean only, so p99.9 is not
// available from the framework. For reference the program then runs a bare sleep_until loop at
// the same rate and length (the mechanism RunLoop uses, without the framework) and prints its
// p50/p99/p99.9/max from raw samples, to tell scheduler jitter from framework cost.
// Usage: rsoi_realtime_bench [seconds] [--no-baseline]
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "bench_support.hpp"

namespace rsoi::bench {
namespace {

constexpr double kRateHz = 1000.0;
constexpr std::int64_t kPeriodNs = 1'000'000;

double Us(std::uint64_t ns) { return static_cast<double>(ns) * 1e-3; }

struct Baseline {
  std::uint64_t count = 0, p50 = 0, p99 = 0, p999 = 0, max = 0, late = 0;
};

/// sleep_until on absolute 1 kHz releases, as Deployment::RunLoop does, recording every wake.
Baseline SleepUntilBaseline(double duration_s) {
  using Clock = std::chrono::steady_clock;
  const auto n = static_cast<std::size_t>(duration_s * kRateHz);
  std::vector<std::uint64_t> lat(n);
  Baseline b;
  const Clock::time_point t0 = Clock::now();
  for (std::size_t k = 0; k < n; ++k) {
    const Clock::time_point release = t0 + std::chrono::nanoseconds(static_cast<std::int64_t>(k) * kPeriodNs);
    std::this_thread::sleep_until(release);
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - release).count();
    lat[k] = ns < 0 ? 0 : static_cast<std::uint64_t>(ns);
    if (ns > kPeriodNs) ++b.late;
  }
  if (n == 0) return b;
  std::vector<std::uint64_t> sorted = lat;
  std::sort(sorted.begin(), sorted.end());
  const auto at = [&](double q) { return sorted[static_cast<std::size_t>(q * static_cast<double>(n - 1))]; };
  b.count = n;
  b.p50 = at(0.50);
  b.p99 = at(0.99);
  b.p999 = at(0.999);
  b.max = sorted.back();
  return b;
}

const char* PolicyName(int policy) {
  switch (policy) {
    case SCHED_FIFO:
      return "SCHED_FIFO";
    case SCHED_RR:
      return "SCHED_RR";
    case SCHED_OTHER:
      return "SCHED_OTHER";
    default:
      return "other";
  }
}

int Main(int argc, char** argv) {
  double duration_s = 10.0;
  bool baseline = true;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-baseline") == 0) {
      baseline = false;
    } else {
      duration_s = std::stod(argv[i]);
    }
  }
  if (!(duration_s > 0)) {
    std::fprintf(stderr, "usage: rsoi_realtime_bench [seconds > 0] [--no-baseline]\n");
    return 2;
  }
  spdlog::set_level(spdlog::level::warn);

  TempDir dir;
  const auto manifest = WriteRelayChainManifest(dir.path(), 1, "real", kRateHz, duration_s);
  std::unique_ptr<framework::Deployment> d = BuildDeployment(manifest, dir.path() / "out");
  std::printf("running 1 x test_relay at %.0f Hz, clock real, for %.1f s ...\n", kRateHz, duration_s);
  std::fflush(stdout);
  const framework::ExitCode rc = d->Run();
  const nlohmann::json summary = d->Summary();
  const nlohmann::json& g = summary["rate_groups"][0];
  const nlohmann::json& w = g["wake_latency_ns"];
  const nlohmann::json& step = summary["instances"][0]["step_ns"];

  std::printf("\nexit code %d, %.3f s wall, real-time scheduling: %s\n", static_cast<int>(rc),
              summary["wall_s"].get<double>(), summary["realtime_scheduling"]["note"].get<std::string>().c_str());
  std::printf("ticks %llu, deadline misses %llu\n", static_cast<unsigned long long>(g["ticks"].get<std::uint64_t>()),
              static_cast<unsigned long long>(g["deadline_misses"].get<std::uint64_t>()));
  std::printf("\n%-34s %8s %9s %9s %9s %9s %9s\n", "us", "count", "p50", "p99", "p99.9", "max", "mean");
  std::printf("%-34s %8llu %9.2f %9.2f %9.2f %9.2f %9.2f\n", "framework wake latency",
              static_cast<unsigned long long>(w["count"].get<std::uint64_t>()), Us(w["p50"].get<std::uint64_t>()),
              Us(w["p99"].get<std::uint64_t>()), Us(w["p999"].get<std::uint64_t>()), Us(w["max"].get<std::uint64_t>()),
              w["mean"].get<double>() * 1e-3);
  std::printf("%-34s %8llu %9.2f %9.2f %9.2f %9.2f %9.2f\n", "framework step time (r0)",
              static_cast<unsigned long long>(step["count"].get<std::uint64_t>()), Us(step["p50"].get<std::uint64_t>()),
              Us(step["p99"].get<std::uint64_t>()), Us(step["p999"].get<std::uint64_t>()),
              Us(step["max"].get<std::uint64_t>()), step["mean"].get<double>() * 1e-3);
  if (baseline) {
    const Baseline b = SleepUntilBaseline(duration_s);
    const std::string label = fmt::format("bare sleep_until ({})", PolicyName(sched_getscheduler(0)));
    std::printf("%-34s %8llu %9.2f %9.2f %9.2f %9.2f %9s   (%llu wakes > 1 period late)\n", label.c_str(),
                static_cast<unsigned long long>(b.count), Us(b.p50), Us(b.p99), Us(b.p999), Us(b.max), "",
                static_cast<unsigned long long>(b.late));
  }
  std::printf("\nframework percentiles are histogram bucket midpoints (~3 %% resolution), max is exact.\n");
  std::printf("\nsummary JSON:\n%s\n", summary.dump(2).c_str());
  return rc == framework::ExitCode::kOk ? 0 : 1;
}

}  // namespace
}  // namespace rsoi::bench

int main(int argc, char** argv) {
  try {
    return rsoi::bench::Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rsoi_realtime_bench: %s\n", e.what());
    return 1;
  }
}
