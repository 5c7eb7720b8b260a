// bridge/openigtlink timed against the reference, in one run (Google Benchmark, manual time):
//
//   BM_BridgeTransformLatency    a real-clock 1 kHz deployment streams a pose; a libOpenIGTLink
//                                receiver (ReceiveClient's code: header, body, Unpack(1) with CRC)
//                                measures receipt wall time minus the header timestamp, which the
//                                bridge takes at the tick's hand-off (timestamps: wall)
//   BM_ReferenceTransformLatency the reference TrackerClient (built from Debian's example sources)
//                                at 1000 fps into the same receiver: it stamps just before Pack/Send
//   BM_BridgeImageThroughput     the same deployment handing over a 640 x 384 rgb8 image every tick
//                                (1000/s offered); delivered images/s and MB/s at the receiver
//   BM_ReferenceImageThroughput  a libOpenIGTLink sender loop (ImagerClient's path: ImageMessage,
//                                AllocateScalars, memcpy, Pack, Send) of the same image, as fast as
//                                it goes, into the same receiver
//
// Figures, not tests: nothing is compared with a threshold. Usage:
//   build/tests/bench/rsoi_igtl_bench [--benchmark_filter=...]
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <igtlClientSocket.h>
#include <igtlImageMessage.h>
#include <igtlMessageHeader.h>
#include <igtlServerSocket.h>
#include <igtlTransformMessage.h>

#include "bench_support.hpp"

namespace {

using nlohmann::json;

double WallNs() {
  return static_cast<double>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

// An ephemeral port the kernel hands out (bound and released at once).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

struct Received {
  std::vector<double> latency_ns;
  std::uint64_t messages = 0, bytes = 0, bad_crc = 0;
  double first_ns = 0, last_ns = 0;
};

// ReceiveClient's loop: header, then the body into a message of its type, Unpack(1) (CRC-64).
void ReceiveAll(igtl::Socket* socket, Received& r, std::atomic<bool>& stop) {
  auto header = igtl::MessageHeader::New();
  auto ts = igtl::TimeStamp::New();
  while (!stop) {
    header->InitPack();
    if (socket->Receive(header->GetPackPointer(), header->GetPackSize()) != header->GetPackSize()) return;
    header->Unpack();
    const double now = WallNs();
    igtl::MessageBase::Pointer body;
    if (std::strcmp(header->GetDeviceType(), "TRANSFORM") == 0) {
      body = igtl::TransformMessage::New();
    } else if (std::strcmp(header->GetDeviceType(), "IMAGE") == 0) {
      body = igtl::ImageMessage::New();
    } else {
      socket->Skip(header->GetBodySizeToRead(), 0);
      continue;
    }
    body->SetMessageHeader(header);
    body->AllocatePack();
    if (socket->Receive(body->GetPackBodyPointer(), body->GetPackBodySize()) != body->GetPackBodySize()) return;
    if (!(body->Unpack(1) & igtl::MessageHeader::UNPACK_BODY)) {
      ++r.bad_crc;
      continue;
    }
    header->GetTimeStamp(ts);
    unsigned int sec = 0, nsec = 0;
    ts->GetTimeStamp(&sec, &nsec);
    const double done = WallNs();
    r.latency_ns.push_back(now - (static_cast<double>(sec) * 1e9 + nsec));
    r.bytes += static_cast<std::uint64_t>(header->GetPackSize() + body->GetPackBodySize());
    if (r.messages++ == 0) r.first_ns = done;
    r.last_ns = done;
  }
}

void Report(benchmark::State& state, Received& r, bool latency) {
  if (r.messages == 0) {
    state.SkipWithError("nothing received");
    return;
  }
  const double span_s = std::max(1e-9, (r.last_ns - r.first_ns) * 1e-9);
  state.SetIterationTime(span_s);
  state.counters["messages"] = static_cast<double>(r.messages);
  state.counters["bad_crc"] = static_cast<double>(r.bad_crc);
  state.counters["per_s"] = static_cast<double>(r.messages - 1) / span_s;
  state.counters["MB_per_s"] = static_cast<double>(r.bytes) / span_s / 1e6;
  if (latency) {
    std::sort(r.latency_ns.begin(), r.latency_ns.end());
    auto q = [&](double p) {
      return r.latency_ns[static_cast<std::size_t>(p * static_cast<double>(r.latency_ns.size() - 1))] * 1e-3;
    };
    state.counters["p50_us"] = q(0.5);
    state.counters["p99_us"] = q(0.99);
    state.counters["max_us"] = r.latency_ns.back() * 1e-3;
  }
}

// A real-clock deployment: the scene's pose (and, with image_every 1, a 640 x 384 rgb8 image) at
// 1 kHz into the bridge, which waits for this receiver before the first tick.
void RunBridge(benchmark::State& state, bool images, double seconds) {
  rsoi::bench::TempDir dir;
  const int port = FreePort();
  json scene = {{"width", 640}, {"height", 384}, {"encoding", "rgb8"}, {"image_every", images ? 1 : 100000000}};
  json bridge = {{"port", port}, {"wait_for_clients", 1}, {"timestamps", "wall"}, {"client_image_queue", 2}};
  json m = {{"rsoi", 1}, {"name", "igtl_bench"}, {"clock", "real"}, {"duration", seconds}};
  m["instances"] = {{{"id", "scene"}, {"plugin", "test_igtl_scene"}, {"config", scene}},
                    {{"id", "bridge"}, {"plugin", "openigtlink"}, {"config", bridge}}};
  m["connections"] = {
      {{"from", images ? "scene.image" : "scene.pose"}, {"to", images ? "bridge.image" : "bridge.pose"}}};
  const auto path = dir.path() / "igtl_bench.json";
  std::ofstream(path) << m.dump(2);
  rsoi::framework::ValidationOptions vopts;
  vopts.plugin_path = {RSOI_PLUGIN_DIR, RSOI_SCENE_PLUGIN_DIR};
  vopts.search_default_paths = false;
  rsoi::framework::Diagnostics diags;
  auto validated = rsoi::framework::ValidateManifest(path, vopts, diags);
  if (!validated) {
    state.SkipWithError(diags.empty() ? "invalid manifest" : diags.front().ToString().c_str());
    return;
  }
  rsoi::framework::RunOptions ropts;
  ropts.output_dir = (dir.path() / "out").string();
  ropts.progress = false;
  auto d = rsoi::framework::Deployment::Create(std::move(*validated), std::move(ropts));
  std::thread runner([&] { (void)d->Run(); });
  auto socket = igtl::ClientSocket::New();
  while (socket->ConnectToServer("127.0.0.1", port) != 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  Received r;
  std::atomic<bool> stop{false};
  ReceiveAll(socket, r, stop);  // until the bridge closes at the end of the run
  runner.join();
  Report(state, r, !images);
  const json s = d->Summary();
  for (const auto& i : s["instances"]) {
    if (i["id"] == "bridge") state.counters["tick_p99_us"] = i["step_ns"]["p99"].get<double>() * 1e-3;
  }
  std::ifstream counters(dir.path() / "out" / "openigtlink_bridge.json");
  const json c = json::parse(counters);
  state.counters["image_drops"] = c["image_drops"].get<double>();
  state.counters["handoff_drops"] = c["handoff_drops"].get<double>();
}

void BM_BridgeTransformLatency(benchmark::State& state) {
  for (auto _ : state) RunBridge(state, false, 5.0);
}
BENCHMARK(BM_BridgeTransformLatency)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_BridgeImageThroughput(benchmark::State& state) {
  for (auto _ : state) RunBridge(state, true, 3.0);
}
BENCHMARK(BM_BridgeImageThroughput)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

// The reference sender connects to this process's server.
void Serve(benchmark::State& state, int port, const std::function<void()>& start_sender, double seconds, bool latency) {
  auto server = igtl::ServerSocket::New();
  if (server->CreateServer(port) != 0) {
    state.SkipWithError("cannot listen");
    return;
  }
  start_sender();
  igtl::ClientSocket::Pointer socket;
  for (int i = 0; i < 500 && socket.IsNull(); ++i) socket = server->WaitForConnection(10);
  if (socket.IsNull()) {
    state.SkipWithError("the reference sender never connected");
    return;
  }
  Received r;
  std::atomic<bool> stop{false};
  std::thread timer([&] {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    stop = true;
  });
  ReceiveAll(socket, r, stop);
  timer.join();
  socket->CloseSocket();
  server->CloseSocket();
  Report(state, r, latency);
}

void BM_ReferenceTransformLatency(benchmark::State& state) {
  for (auto _ : state) {
    const int port = FreePort();
    pid_t child = -1;
    Serve(
        state, port,
        [&] {
          child = fork();
          if (child == 0) {
            freopen("/dev/null", "w", stdout);
            freopen("/dev/null", "w", stderr);
            const std::string p = std::to_string(port);
            execl(RSOI_IGTL_EXAMPLES "/TrackerClient", "TrackerClient", "127.0.0.1", p.c_str(), "1000", nullptr);
            _exit(127);
          }
        },
        5.0, true);
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
  }
}
BENCHMARK(BM_ReferenceTransformLatency)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_ReferenceImageThroughput(benchmark::State& state) {
  for (auto _ : state) {
    const int port = FreePort();
    std::atomic<bool> done{false};
    std::thread sender;
    Serve(
        state, port,
        [&] {
          sender = std::thread([&] {
            auto socket = igtl::ClientSocket::New();
            while (socket->ConnectToServer("127.0.0.1", port) != 0)
              std::this_thread::sleep_for(std::chrono::milliseconds(5));
            std::vector<std::uint8_t> pixels(640 * 384 * 3, 7);
            auto ts = igtl::TimeStamp::New();
            while (!done) {
              auto img = igtl::ImageMessage::New();
              img->SetDimensions(640, 384, 1);
              img->SetNumComponents(3);
              img->SetScalarTypeToUint8();
              img->SetDeviceName("Image");
              img->AllocateScalars();
              std::memcpy(img->GetScalarPointer(), pixels.data(), pixels.size());
              ts->GetTime();
              img->SetTimeStamp(ts);
              img->Pack();
              if (socket->Send(img->GetPackPointer(), img->GetPackSize()) == 0) break;
            }
            socket->CloseSocket();
          });
        },
        3.0, false);
    done = true;
    sender.join();
  }
}
BENCHMARK(BM_ReferenceImageThroughput)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
