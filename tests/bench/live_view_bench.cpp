// The live view's costs: what a port write pays for its tap on the tick (unwatched, watched and
// decimated, watched at every write), and what the server thread pays per sample (a Wrench as a
// Foxglove CDR frame, a 640 x 384 camera frame as JPEG). Allocations per tick-side write are
// counted: they must be 0.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/ros2/mapping.hpp"
#include "rsoi/type.hpp"
#include "serve/jpeg.hpp"
#include "serve/live_tap.hpp"

namespace {

using rsoi::TimeNs;
using rsoi::framework::LiveTap;
using rsoi::msg::Wrench;

void Push(benchmark::State& state, bool wanted, TimeNs min_period_ns) {
  LiveTap tap(rsoi::TypeOpsOf<Wrench>(), 64, min_period_ns);
  tap.set_wanted(wanted);
  Wrench w;
  w.force = {1.0, 2.0, 3.0};
  TimeNs now = 0;
  std::uint64_t taken = 0;
  // Through the interface, as an output port calls its writers (no devirtualised shortcut).
  rsoi::detail::ChannelWriter* writer = &tap;
  benchmark::DoNotOptimize(writer);
  const std::uint64_t allocs0 = rsoi::bench::AllocationCount();
  for (auto _ : state) {
    now += 1'000'000;  // a 1 kHz port
    writer->Push(&w, now);
    taken += tap.Take([](void*, TimeNs) {}) ? 1 : 0;  // the server thread's side, inline
  }
  state.counters["allocs_per_write"] = benchmark::Counter(static_cast<double>(rsoi::bench::AllocationCount() - allocs0),
                                                          benchmark::Counter::kAvgIterations);
  state.counters["taken_per_write"] =
      benchmark::Counter(static_cast<double>(taken), benchmark::Counter::kAvgIterations);
}

void BM_LiveTapUnwatched(benchmark::State& state) { Push(state, false, 0); }
void BM_LiveTapWatchedDecimatedTo50Hz(benchmark::State& state) { Push(state, true, 20'000'000); }
void BM_LiveTapWatchedEveryWrite(benchmark::State& state) { Push(state, true, 0); }
BENCHMARK(BM_LiveTapUnwatched);
BENCHMARK(BM_LiveTapWatchedDecimatedTo50Hz);
BENCHMARK(BM_LiveTapWatchedEveryWrite);

// The server thread, per sample of a subscribed channel: the CDR payload of a Foxglove frame.
void BM_ServerWrenchFrame(benchmark::State& state) {
  Wrench w;
  w.force = {1.0, 2.0, 3.0};
  const rsoi::ros2::Mapping* m = rsoi::ros2::FindMapping(Wrench::kTypeName, Wrench::kTypeVersion);
  for (auto _ : state) {
    auto buf = std::make_shared<std::vector<std::uint8_t>>();
    rsoi::ros2::CdrWriter cdr(*buf);
    m->encode(&w, 0, 0, cdr);
    benchmark::DoNotOptimize(buf->data());
  }
}
BENCHMARK(BM_ServerWrenchFrame);

// The server thread, per image frame of an open page stream: a 640 x 384 rgb8 frame as JPEG.
void BM_ServerJpeg640x384(benchmark::State& state) {
  rsoi::msg::Image img;
  img.width = 640;
  img.height = 384;
  img.stride = 640 * 3;
  img.encoding = "rgb8";
  auto pixels = std::make_shared<std::vector<std::uint8_t>>(static_cast<std::size_t>(img.stride) * img.height);
  for (std::size_t i = 0; i < pixels->size(); ++i) (*pixels)[i] = static_cast<std::uint8_t>((i * 7) ^ (i >> 9));
  img.data = pixels;
  std::string jpeg;
  for (auto _ : state) {
    rsoi::framework::EncodeJpeg(img, 80, jpeg);
    benchmark::DoNotOptimize(jpeg.data());
  }
  state.counters["jpeg_bytes"] = static_cast<double>(jpeg.size());
}
BENCHMARK(BM_ServerJpeg640x384)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
