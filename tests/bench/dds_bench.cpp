// DDS transport timing (Google Benchmark), run by hand or by dds_vs_ddsperf.sh, never by ctest:
//   DdsWrenchRoundTrip/H    a Wrench to a pong process and back, through the RemoteWriter /
//                           RemoteReader the ports use (p50/p99 counters in microseconds); H:
//                           inline (written by the caller) or thread (by the publisher thread);
//                           secured: thread, both participants with DDS Security (the identities
//                           ping and pong of $RSOI_BENCH_SECURITY, which dds_vs_ddsperf.sh makes
//                           with `rsoi security init tests/bench/dds_bench_secure.json`).
//                           Both ends block in RemoteReader::WaitUnread, as an on_input instance
//                           fed from another process does (the executor's arrival group)
//   IntraWrenchRoundTrip    the same round trip through two intra-process channels
//   Ros2PoseRoundTrip/H     a Pose over the ROS 2 endpoints (PoseStamped, CDR) to the simulated
//                           dVRK (tests/peers/crtk_psm_peer --echo, native Cyclone C) and back
//   DdsCloudOneWay/N        a point cloud of N points (xyz, normals, rgb, row, col) to another
//                           process: write -> taken and converted on the other side (steady clock,
//                           shared by processes on one host), the receiver waiting on arrival
//                           (/N/0: through the publisher thread, /N/1: written inline)
//   DdsCloudOneWaySecured/N the same between secured participants
//   DdsStereoOneWay         the same with a 1280x768 rgb8 stereo pair (5.9 MB)
// The peer processes are this program re-executed with --pong / --cloud-echo, behind the command
// words of $RSOI_BENCH_PEER_PREFIX when set (dds_vs_ddsperf.sh --netns: "ip netns exec NS env
// CYCLONEDDS_URI=...", the peer in another network namespace). The one-way figures compare
// steady-clock stamps of two processes: the same clock on one host, network namespaces included.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "exec/histogram.hpp"
#include "rsoi/msg/all.hpp"
#include "transport/dds/dds_transport.hpp"
#include "transport/intra/channel.hpp"
#include "transport/ros2/ros2_transport.hpp"

namespace {

using namespace rsoi;             // NOLINT
using namespace rsoi::framework;  // NOLINT

constexpr int kDomain = 97;

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string Partition() { return "bench." + std::to_string(getpid()); }

QosDecl Reliable() { return QosDecl{}; }

/// The identity `process` of the security directory in $RSOI_BENCH_SECURITY (its permissions
/// grant partition "bench.secured"), or nothing when unset.
std::optional<ParticipantSecurity> BenchSecurity(const std::string& process) {
  const char* dir = std::getenv("RSOI_BENCH_SECURITY");
  if (dir == nullptr || *dir == '\0') return std::nullopt;
  const std::string d = dir;
  return ParticipantSecurity{d + "/identity_ca.cert.pem",    d + "/" + process + "/cert.pem",
                             d + "/" + process + "/key.pem", d + "/permissions_ca.cert.pem",
                             d + "/governance.p7s",          d + "/" + process + "/permissions.p7s"};
}
constexpr const char* kSecuredPartition = "bench.secured";

/// The words of $RSOI_BENCH_PEER_PREFIX (split at spaces): the command that starts a peer
/// elsewhere, e.g. "ip netns exec NS env CYCLONEDDS_URI=..." (dds_vs_ddsperf.sh --netns); empty
/// when unset (the peer runs beside the bench).
std::vector<std::string> PeerPrefix() {
  std::vector<std::string> words;
  const char* env = std::getenv("RSOI_BENCH_PEER_PREFIX");
  std::istringstream in(env != nullptr ? env : "");
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

/// A child process running this binary in a peer role (behind $RSOI_BENCH_PEER_PREFIX when set);
/// killed on destruction (the prefix's programs exec the peer, so the pid is the peer's).
class Peer {
 public:
  Peer(const char* role, const std::string& partition, Handoff handoff = Handoff::kThread, bool secured = false) {
    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) {
      perror("rsoi_dds_bench: readlink /proc/self/exe");
      std::exit(2);
    }
    self[n] = '\0';
    std::vector<std::string> args = PeerPrefix();
    for (const std::string& a : {std::string(self), std::string(role), partition,
                                 std::string(secured                       ? "secured"
                                             : handoff == Handoff::kThread ? "thread"
                                                                           : "inline")}) {
      args.push_back(a);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string failed = "rsoi_dds_bench: cannot start the peer " + args.front();  // no allocation after fork
    pid_ = fork();
    if (pid_ == 0) {
      execvp(argv[0], argv.data());
      perror(failed.c_str());
      _exit(127);
    }
  }
  ~Peer() {
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
  }
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;

 private:
  pid_t pid_;
};

/// Takes the next sample, blocking in WaitUnread until one arrives: what an arrival group's
/// thread does for an on_input instance whose trigger comes from another process.
template <class T>
bool Await(RemoteReader& r, T& value, std::int64_t give_up_ns) {
  rsoi::detail::SampleInfo info;
  while (!r.Pop(&value, &info)) {
    const std::int64_t left = give_up_ns - SteadyNs();
    if (left <= 0) return false;
    (void)r.WaitUnread(std::min<std::int64_t>(left, 100'000'000));
  }
  return true;
}

void WaitMatched(RemoteReader& r, RemoteWriter& w) {
  const std::int64_t until = SteadyNs() + 10'000'000'000;
  while ((r.stats().matched == 0 || w.stats().matched == 0) && SteadyNs() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void Report(benchmark::State& state, const LatencyHistogram& h) {
  state.counters["p50_us"] = static_cast<double>(h.Quantile(0.50)) * 1e-3;
  state.counters["p99_us"] = static_cast<double>(h.Quantile(0.99)) * 1e-3;
  state.counters["max_us"] = static_cast<double>(h.max()) * 1e-3;
}

void DdsWrenchRoundTrip(benchmark::State& state, Handoff handoff, bool secured) {
  const std::optional<ParticipantSecurity> security = secured ? BenchSecurity("ping") : std::nullopt;
  if (secured && !security) {
    state.SkipWithError(
        "set RSOI_BENCH_SECURITY to a directory of `rsoi security init tests/bench/dds_bench_secure.json`");
    return;
  }
  const std::string part = secured ? kSecuredPartition : Partition();
  Peer pong("--pong", part, handoff, secured);
  auto t = CreateDdsTransport(kDomain, part, handoff, security ? &*security : nullptr);
  auto w = t->CreateWriter("bench/ping", "rsoi.msg.Wrench", 1, Reliable());
  auto r = t->CreateReader("bench/pong", "rsoi.msg.Wrench", 1, Reliable());
  TimeNs now = 0;
  r->SetClock(&now);
  WaitMatched(*r, *w);
  msg::Wrench ping;
  msg::Wrench back;
  for (int i = 0; i < 200; ++i) {  // warm up (and let the pong's reader match too)
    ping.header.seq = static_cast<std::uint64_t>(i);
    w->Push(&ping, 0);
    (void)Await(*r, back, SteadyNs() + 100'000'000);
  }
  LatencyHistogram h;
  std::uint64_t seq = 1'000'000;
  for (auto _ : state) {
    ping.header.seq = ++seq;
    const std::int64_t t0 = SteadyNs();
    w->Push(&ping, 0);
    do {
      if (!Await(*r, back, t0 + 1'000'000'000)) {
        state.SkipWithError("no pong within 1 s");
        return;
      }
    } while (back.header.seq != seq);
    const std::int64_t rtt = SteadyNs() - t0;
    h.Record(rtt);
    state.SetIterationTime(static_cast<double>(rtt) * 1e-9);
  }
  Report(state, h);
}
// "inline": both ends write from the calling thread (the sim clock's way, and every write before
// the publisher threads); "thread": through each side's publisher thread (the real clock's way).
BENCHMARK_CAPTURE(DdsWrenchRoundTrip, inline, Handoff::kInline, false)
    ->UseManualTime()
    ->Iterations(20000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(DdsWrenchRoundTrip, thread, Handoff::kThread, false)
    ->UseManualTime()
    ->Iterations(20000)
    ->Unit(benchmark::kMicrosecond);
// "secured": as "thread", both participants authenticated and every sample encrypted (AES-GCM,
// the governance of `rsoi security init`); against "thread" it is the cost of DDS Security.
BENCHMARK_CAPTURE(DdsWrenchRoundTrip, secured, Handoff::kThread, true)
    ->UseManualTime()
    ->Iterations(20000)
    ->Unit(benchmark::kMicrosecond);

void IntraWrenchRoundTrip(benchmark::State& state) {
  IntraChannel there(TypeOpsOf<msg::Wrench>(), Policy::kLatest, 1, false);
  IntraChannel back(TypeOpsOf<msg::Wrench>(), Policy::kLatest, 1, false);
  msg::Wrench ping;
  msg::Wrench pong;
  msg::Wrench got;
  rsoi::detail::SampleInfo info;
  LatencyHistogram h;
  for (auto _ : state) {
    const std::int64_t t0 = SteadyNs();
    ++ping.header.seq;
    there.Push(&ping, 0);
    (void)there.Pop(&pong, &info);
    back.Push(&pong, 0);
    (void)back.Pop(&got, &info);
    benchmark::DoNotOptimize(got);
    h.Record(SteadyNs() - t0);
  }
  Report(state, h);
}
BENCHMARK(IntraWrenchRoundTrip)->Iterations(1'000'000);

/// A child process running the simulated dVRK (tests/peers/crtk_psm_peer) in echo mode: each
/// servo_cp it takes goes straight back on measured_cp.
class EchoPeer {
 public:
  explicit EchoPeer(int domain) {
    pid_ = fork();
    if (pid_ == 0) {
      const std::string d = std::to_string(domain);
      if (!freopen("/dev/null", "w", stdout)) _exit(126);
      execl(CRTK_PEER, "crtk_psm_peer", "--domain", d.c_str(), "--echo", static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~EchoPeer() {
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
  }
  EchoPeer(const EchoPeer&) = delete;
  EchoPeer& operator=(const EchoPeer&) = delete;

 private:
  pid_t pid_;
};

// A Pose through the ROS 2 endpoints the ports use (CDR of the ROS 2 mapping on raw-CDR topics,
// geometry_msgs/msg/PoseStamped) to a native Cyclone program and back: /PSM1/servo_cp out,
// /PSM1/measured_cp in. The sample is recognised by its stamp (ROS 2 has no sequence number).
void Ros2PoseRoundTrip(benchmark::State& state, Handoff handoff) {
  const int domain = kDomain - 2;
  EchoPeer peer(domain);
  auto t = CreateRos2Transport(domain, false, handoff);
  QosDecl qos = *Ros2QosProfile("default");
  auto w = t->CreateWriter("/PSM1/servo_cp", "rsoi.msg.Pose", 1, qos);
  auto r = t->CreateReader("/PSM1/measured_cp", "rsoi.msg.Pose", 1, qos);
  TimeNs now = 0;
  r->SetClock(&now);
  WaitMatched(*r, *w);
  msg::Pose ping;
  msg::Pose back;
  for (int i = 0; i < 200; ++i) {
    ping.header.stamp_ns = i + 1;
    w->Push(&ping, 0);
    (void)Await(*r, back, SteadyNs() + 100'000'000);
  }
  LatencyHistogram h;
  TimeNs id = 1'000'000;
  for (auto _ : state) {
    ping.header.stamp_ns = ++id;
    const std::int64_t t0 = SteadyNs();
    w->Push(&ping, 0);
    do {
      if (!Await(*r, back, t0 + 1'000'000'000)) {
        state.SkipWithError("no echo within 1 s");
        return;
      }
    } while (back.header.stamp_ns != id);
    const std::int64_t rtt = SteadyNs() - t0;
    h.Record(rtt);
    state.SetIterationTime(static_cast<double>(rtt) * 1e-9);
  }
  Report(state, h);
}
BENCHMARK_CAPTURE(Ros2PoseRoundTrip, inline, Handoff::kInline)
    ->UseManualTime()
    ->Iterations(20000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Ros2PoseRoundTrip, thread, Handoff::kThread)
    ->UseManualTime()
    ->Iterations(20000)
    ->Unit(benchmark::kMicrosecond);

msg::PointCloud Cloud(std::size_t n) {
  auto d = std::make_shared<msg::PointCloudData>();
  d->xyz.assign(n, Eigen::Vector3f(0.01f, 0.02f, 0.1f));
  d->normals.assign(n, Eigen::Vector3f(0.f, 0.f, 1.f));
  d->rgb.assign(n, {1, 2, 3});
  d->row.assign(n, 7);
  d->col.assign(n, 9);
  msg::PointCloud c;
  c.data = std::move(d);
  return c;
}

/// A cloud of state.range(0) points one way to the echo process, and its answer back; secured:
/// both participants with DDS Security (every fragment of the cloud encrypted).
void CloudOneWay(benchmark::State& state, Handoff handoff, bool secured) {
  const std::optional<ParticipantSecurity> security = secured ? BenchSecurity("ping") : std::nullopt;
  if (secured && !security) {
    state.SkipWithError("set RSOI_BENCH_SECURITY (dds_vs_ddsperf.sh grants the cloud topics)");
    return;
  }
  const std::string part = secured ? kSecuredPartition : Partition();
  Peer echo("--cloud-echo", part, handoff, secured);
  auto t = CreateDdsTransport(kDomain, part, handoff, security ? &*security : nullptr);
  auto w = t->CreateWriter("bench/cloud", "rsoi.msg.PointCloud", 1, Reliable());
  auto r = t->CreateReader("bench/cloud_latency", "rsoi.msg.Vector3", 1, Reliable());
  TimeNs now = 0;
  r->SetClock(&now);
  WaitMatched(*r, *w);
  msg::PointCloud cloud = Cloud(static_cast<std::size_t>(state.range(0)));
  msg::Vector3 latency;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  LatencyHistogram h;
  std::uint64_t seq = 0;
  for (auto _ : state) {
    cloud.header.seq = ++seq;
    cloud.header.stamp_ns = SteadyNs();
    w->Push(&cloud, 0);
    // The echo answers with the one-way latency it measured on arrival (x, ns).
    do {
      if (!Await(*r, latency, SteadyNs() + 2'000'000'000)) {
        state.SkipWithError("no answer within 2 s");
        return;
      }
    } while (latency.header.seq != seq);
    const auto one_way = static_cast<std::int64_t>(latency.value.x());
    h.Record(one_way);
    state.SetIterationTime(static_cast<double>(one_way) * 1e-9);
  }
  Report(state, h);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0) * 35);  // bytes a point
}

void DdsCloudOneWay(benchmark::State& state) {
  CloudOneWay(state, state.range(1) == 1 ? Handoff::kInline : Handoff::kThread, false);
}
// Args: points, and 0 = through the publisher thread (the real clock's way) or 1 = written inline.
BENCHMARK(DdsCloudOneWay)
    ->Args({8000, 0})
    ->Args({100000, 0})
    ->Args({100000, 1})
    ->UseManualTime()
    ->Iterations(200)
    ->Unit(benchmark::kMicrosecond);

// The same one way with both participants secured (through the publisher thread).
void DdsCloudOneWaySecured(benchmark::State& state) { CloudOneWay(state, Handoff::kThread, true); }
BENCHMARK(DdsCloudOneWaySecured)
    ->Arg(8000)
    ->Arg(100000)
    ->UseManualTime()
    ->Iterations(200)
    ->Unit(benchmark::kMicrosecond);

msg::Image Picture(std::uint32_t w, std::uint32_t h, std::uint8_t fill) {
  msg::Image im;
  im.width = w;
  im.height = h;
  im.stride = w * 3;
  im.encoding = "rgb8";
  im.data = std::make_shared<const std::vector<std::uint8_t>>(static_cast<std::size_t>(im.stride) * h, fill);
  return im;
}

void DdsStereoOneWay(benchmark::State& state) {
  const std::string part = Partition();
  Peer echo("--stereo-echo", part);
  auto t = CreateDdsTransport(kDomain, part);
  auto w = t->CreateWriter("bench/stereo", "rsoi.msg.StereoImage", 1, Reliable());
  auto r = t->CreateReader("bench/stereo_latency", "rsoi.msg.Vector3", 1, Reliable());
  TimeNs now = 0;
  r->SetClock(&now);
  WaitMatched(*r, *w);
  msg::StereoImage pair{{}, Picture(1280, 768, 1), Picture(1280, 768, 2)};
  msg::Vector3 latency;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  LatencyHistogram h;
  std::uint64_t seq = 0;
  for (auto _ : state) {
    pair.header.seq = ++seq;
    pair.header.stamp_ns = SteadyNs();
    w->Push(&pair, 0);
    do {
      if (!Await(*r, latency, SteadyNs() + 2'000'000'000)) {
        state.SkipWithError("no answer within 2 s");
        return;
      }
    } while (latency.header.seq != seq);
    const auto one_way = static_cast<std::int64_t>(latency.value.x());
    h.Record(one_way);
    state.SetIterationTime(static_cast<double>(one_way) * 1e-9);
  }
  Report(state, h);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 * 1280 * 768 * 3);
}
BENCHMARK(DdsStereoOneWay)->UseManualTime()->Iterations(200)->Unit(benchmark::kMicrosecond);

volatile sig_atomic_t g_stop = 0;
extern "C" void OnTerm(int) { g_stop = 1; }

int Pong(const std::string& part, Handoff handoff, bool secured) {
  const std::optional<ParticipantSecurity> security = secured ? BenchSecurity("pong") : std::nullopt;
  auto t = CreateDdsTransport(kDomain, part, handoff, security ? &*security : nullptr);
  auto r = t->CreateReader("bench/ping", "rsoi.msg.Wrench", 1, Reliable());
  auto w = t->CreateWriter("bench/pong", "rsoi.msg.Wrench", 1, Reliable());
  TimeNs now = 0;
  r->SetClock(&now);
  msg::Wrench v;
  rsoi::detail::SampleInfo info;
  while (!g_stop) {
    if (r->Pop(&v, &info)) {
      w->Push(&v, 0);
    } else {
      (void)r->WaitUnread(100'000'000);
    }
  }
  return 0;
}

/// Answers each large sample of type T on `topic` with the one-way latency it measured on its
/// arrival (taken and converted), waiting on arrival in between.
template <class T>
int LargeEcho(const std::string& part, const char* topic, const char* answer_topic, Handoff handoff, bool secured) {
  const std::optional<ParticipantSecurity> security = secured ? BenchSecurity("pong") : std::nullopt;
  auto t = CreateDdsTransport(kDomain, part, handoff, security ? &*security : nullptr);
  auto r = t->CreateReader(topic, std::string(T::kTypeName), 1, Reliable());
  auto w = t->CreateWriter(answer_topic, "rsoi.msg.Vector3", 1, Reliable());
  TimeNs now = 0;
  r->SetClock(&now);
  T value;
  msg::Vector3 answer;
  rsoi::detail::SampleInfo info;
  while (!g_stop) {
    if (!r->Pop(&value, &info)) {
      (void)r->WaitUnread(100'000'000);
      continue;
    }
    answer.value.x() = static_cast<double>(SteadyNs() - value.header.stamp_ns);
    answer.header.seq = value.header.seq;
    w->Push(&answer, 0);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string role = argc == 4 ? argv[1] : "";
  if (role == "--pong" || role == "--cloud-echo" || role == "--stereo-echo") {
    signal(SIGTERM, OnTerm);
    const bool secured = std::strcmp(argv[3], "secured") == 0;
    const Handoff handoff = secured || std::strcmp(argv[3], "thread") == 0 ? Handoff::kThread : Handoff::kInline;
    if (role == "--pong") return Pong(argv[2], handoff, secured);
    if (role == "--cloud-echo")
      return LargeEcho<msg::PointCloud>(argv[2], "bench/cloud", "bench/cloud_latency", handoff, secured);
    return LargeEcho<msg::StereoImage>(argv[2], "bench/stereo", "bench/stereo_latency", handoff, secured);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
