// The recorder's costs (rsoi run --record, framework/record): what a recorded port adds to the
// tick (a tap's Push: one copy into a pre-made slot, no allocation), what the writer thread
// spends per message (ROS 2 CDR encoding, MCAP chunking and compression), and the writer's disk
// bandwidth, to be set beside `dd` to the same directory in the same run (record_vs_dd.sh).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "alloc_counter.hpp"
#include "record/recorder.hpp"
#include "rsoi/mcap/mcap.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/ros2/mapping.hpp"

namespace rsoi::bench {
namespace {

namespace fs = std::filesystem;

std::string TempFile(const std::string& name) {
  const char* dir = std::getenv("RSOI_BENCH_DIR");
  return (fs::path(dir ? dir : "/tmp") / ("rsoi_record_bench_" + std::to_string(getpid()) + "_" + name)).string();
}

msg::Image MakeImage(std::uint32_t w, std::uint32_t h) {
  msg::Image img;
  img.width = w, img.height = h, img.stride = 3 * w, img.encoding = "rgb8";
  auto px = std::make_shared<std::vector<std::uint8_t>>(std::size_t{3} * w * h);
  std::uint32_t x = 12345;
  for (auto& p : *px) p = static_cast<std::uint8_t>((x = x * 1664525u + 1013904223u) >> 24);  // camera-like noise
  img.data = px;
  return img;
}

// The tick's share: Push into a tap while the writer thread drains it to a real file. The ring
// holds every iteration (50,000 pushes into 65,536 slots), so this is the copy path a tick pays,
// not the drop path of a ring the writer cannot keep up with.
template <class T>
void BM_TapPush(benchmark::State& state, T value, const char* name) {
  const std::string file = TempFile(std::string("tap_") + name + ".mcap");
  framework::RecordOptions options;
  options.path = file;
  options.compression = mcap::Compression::kLz4;
  options.queue_depth = 65536;
  framework::Recorder recorder(options, nullptr);
  rsoi::detail::ChannelWriter* tap = recorder.AddStream("/bench/out", TypeOpsOf<T>());
  recorder.Start({{"version", "bench"}});
  TimeNs now = 0;
  const std::uint64_t allocations = AllocationCount();
  for (auto _ : state) {
    value.header.seq++;
    tap->Push(&value, now += 1'000'000);
  }
  state.counters["allocs_per_push"] = benchmark::Counter(static_cast<double>(AllocationCount() - allocations) /
                                                         static_cast<double>(state.iterations()));
  recorder.Finish({});
  const auto streams = recorder.Streams();
  state.counters["dropped_pct"] =
      100.0 * static_cast<double>(streams[0].dropped) / static_cast<double>(state.iterations());
  fs::remove(file);
}
BENCHMARK_CAPTURE(BM_TapPush, Wrench, msg::Wrench{}, "wrench")->Iterations(50000);
BENCHMARK_CAPTURE(BM_TapPush, Pose, msg::Pose{}, "pose")->Iterations(50000);
BENCHMARK_CAPTURE(BM_TapPush, Image640x384, MakeImage(640, 384), "image")->Iterations(50000);

// The writer thread's share, per message: the ROS 2 CDR encoding ...
template <class T>
void BM_EncodeCdr(benchmark::State& state, T value) {
  std::vector<std::uint8_t> bytes;
  ros2::CdrWriter w(bytes);
  for (auto _ : state) {
    ros2::Encode(value, w);
    benchmark::DoNotOptimize(bytes.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK_CAPTURE(BM_EncodeCdr, Wrench, msg::Wrench{});
BENCHMARK_CAPTURE(BM_EncodeCdr, Image640x384, MakeImage(640, 384));
BENCHMARK_CAPTURE(BM_EncodeCdr, PointCloud20k, [] {
  msg::PointCloud c;
  auto d = std::make_shared<msg::PointCloudData>();
  for (int i = 0; i < 20000; ++i) {
    d->xyz.emplace_back(0.001f * static_cast<float>(i), 0.1f, 0.2f);
    d->rgb.push_back({1, 2, 3});
  }
  c.data = d;
  return c;
}());

// ... and the MCAP writer (chunk, index, compress, write) for 100-byte messages and for images.
void BM_McapWrite(benchmark::State& state, mcap::Compression compression, std::size_t size) {
  const std::string file = TempFile("write.mcap");
  std::vector<std::uint8_t> payload(size);
  std::uint32_t x = 1;
  for (auto& p : payload) p = static_cast<std::uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
  mcap::Writer w;
  w.Open(file, {.compression = compression, .chunk_size = 4u << 20});
  const auto channel = w.AddChannel(w.AddSchema("bench", "ros2msg", "uint8[] data"), "/bench", "cdr");
  std::uint64_t t = 0;
  for (auto _ : state) {
    w.Write(channel, 0, t, t, payload.data(), payload.size());
    t += 1000;
  }
  w.Close();
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * size));
  state.counters["file_over_raw"] =
      static_cast<double>(fs::file_size(file)) / static_cast<double>(state.iterations() * size);
  fs::remove(file);
}
BENCHMARK_CAPTURE(BM_McapWrite, Small_none, mcap::Compression::kNone, 100);
BENCHMARK_CAPTURE(BM_McapWrite, Small_lz4, mcap::Compression::kLz4, 100);
BENCHMARK_CAPTURE(BM_McapWrite, Small_zstd, mcap::Compression::kZstd, 100);
BENCHMARK_CAPTURE(BM_McapWrite, Image_none, mcap::Compression::kNone, 640 * 384 * 3);
BENCHMARK_CAPTURE(BM_McapWrite, Image_lz4, mcap::Compression::kLz4, 640 * 384 * 3);
BENCHMARK_CAPTURE(BM_McapWrite, Image_zstd, mcap::Compression::kZstd, 640 * 384 * 3);

}  // namespace
}  // namespace rsoi::bench

BENCHMARK_MAIN();
