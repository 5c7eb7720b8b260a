#include "exec/executor.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

#include <spdlog/spdlog.h>

#include "exec/run_report.hpp"
#include "exec/wall_clock.hpp"
#include "graph/graph.hpp"

namespace rsoi::framework {

using rsoi::detail::ComponentAccess;

std::uint64_t DeriveSeed(std::uint64_t manifest_seed, std::string_view instance_id) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (char c : instance_id) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  std::uint64_t z = manifest_seed + 0x9E3779B97F4A7C15ull * (h | 1);  // SplitMix64 finaliser
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::size_t Executor::GroupFor(double rate_hz) {
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    if (groups_[g].rate_hz == rate_hz) return g;
  }
  RateGroup g;
  g.rate_hz = rate_hz;
  g.period_ns = std::max<TimeNs>(1, FromSeconds(1.0 / rate_hz));
  groups_.push_back(std::move(g));
  return groups_.size() - 1;
}

std::size_t Executor::ArrivalGroupFor(RemoteReader* reader) {
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    if (groups_[g].arrival == reader) return g;
  }
  RateGroup g;
  g.arrival = reader;
  groups_.push_back(std::move(g));
  return groups_.size() - 1;
}

std::size_t Executor::GroupOf(std::size_t i, const Wiring& wiring) {
  const Manifest& m = v_.manifest;
  std::size_t current = i;
  for (std::size_t hops = 0; hops <= m.instances.size(); ++hops) {
    const TriggerSpec& t = v_.trigger_of[current];
    if (t.kind == TriggerSpec::Kind::kPeriodic) return GroupFor(t.rate_hz);
    const InstanceDecl* writer = nullptr;
    RemoteReader* remote = nullptr;
    for (const auto& c : m.connections) {
      if (c.to.instance == m.instances[current].id && c.to.port == t.port) {
        writer = m.FindInstance(c.from.instance);
        remote = wiring.remote_reader(c.index);
      }
    }
    for (const auto& e : m.ros2) {
      if (e.port.instance == m.instances[current].id && e.port.port == t.port && wiring.ros2_reader(e.index))
        remote = wiring.ros2_reader(e.index);
    }
    const bool elsewhere = writer == nullptr || !local_.IsLocal(writer->index);
    if (remote != nullptr && elsewhere && m.clock == ClockKind::kReal) return ArrivalGroupFor(remote);
    if (elsewhere) break;
    current = writer->index;
  }
  return groups_.empty() ? GroupFor(1000.0) : 0;
}

Executor::Executor(const ValidatedDeployment& v, const LocalInstances& local, const Wiring& wiring,
                   rsoi::detail::RuntimeServices* services)
    : v_(v), local_(local) {
  const Manifest& m = v_.manifest;
  const std::size_t n = m.instances.size();
  // Periodic groups first, fastest first, so ties in time run high rates first.
  std::vector<double> rates;
  for (const auto& inst : local_.list()) {
    const TriggerSpec& t = v_.trigger_of[inst->index()];
    if (t.kind == TriggerSpec::Kind::kPeriodic) rates.push_back(t.rate_hz);
  }
  std::sort(rates.begin(), rates.end(), std::greater<>());
  rates.erase(std::unique(rates.begin(), rates.end()), rates.end());
  for (double r : rates) (void)GroupFor(r);
  // The first group leads (mode changes, progress): a periodic one, 1 kHz when nothing else is.
  if (groups_.empty() && m.clock == ClockKind::kReal && local_.size() > 0) (void)GroupFor(1000.0);
  std::vector<std::size_t> group_of(n, 0);  // per manifest instance (local ones only)
  for (const auto& inst : local_.list()) group_of[inst->index()] = GroupOf(inst->index(), wiring);

  std::vector<GraphEdge> edges;
  for (const auto& c : m.connections) {
    const InstanceDecl* a = m.FindInstance(c.from.instance);
    const InstanceDecl* b = m.FindInstance(c.to.instance);
    if (a && b && wiring.channel(c.index) && !c.delay && group_of[a->index] == group_of[b->index]) {
      edges.push_back({a->index, b->index, c.index});
    }
  }
  for (std::size_t i : TopologicalOrder(n, edges)) {
    Instance* inst = local_.AtManifestIndex(i);
    if (inst == nullptr) continue;
    RateGroup& g = groups_[group_of[i]];
    Member member{inst, nullptr, nullptr};
    const TriggerSpec& t = v_.trigger_of[i];
    for (const auto& c : m.connections) {
      if (c.to.instance != inst->id()) continue;
      if (RemoteReader* r = wiring.remote_reader(c.index)) r->SetClock(&g.now);
      if (t.kind == TriggerSpec::Kind::kOnInput && c.to.port == t.port) {
        member.trigger = wiring.channel(c.index);
        member.remote_trigger = wiring.remote_reader(c.index);
      }
    }
    for (const auto& e : m.ros2) {
      RemoteReader* r = wiring.ros2_reader(e.index);
      if (r == nullptr || e.port.instance != inst->id()) continue;
      r->SetClock(&g.now);
      if (t.kind == TriggerSpec::Kind::kOnInput && e.port.port == t.port) member.remote_trigger = r;
    }
    ComponentAccess::Setup(inst->component(), inst->id(), services, &g.now,
                           t.kind == TriggerSpec::Kind::kPeriodic ? g.period_ns : 0, DeriveSeed(m.seed, inst->id()));
    g.members.push_back(member);
  }
  for (const auto& c : m.connections) {
    const InstanceDecl* a = m.FindInstance(c.from.instance);
    if (c.delay && a != nullptr && wiring.channel(c.index))
      groups_[group_of[a->index]].delayed.push_back(wiring.channel(c.index));
  }
}

std::vector<Instance*> Executor::Order() const {
  std::vector<Instance*> order;
  order.reserve(local_.size());
  for (const auto& g : groups_) {
    for (const auto& member : g.members) order.push_back(member.instance);
  }
  return order;
}

void Executor::RunTick(RateGroup& g, TimeNs now) {
  g.now = now;
  for (const Member& member : g.members) {
    if (!member.Triggered()) continue;
    member.instance->Step();
  }
  for (IntraChannel* ch : g.delayed) ch->Commit();
  ++g.ticks;
}

void Executor::CountMisses(RateGroup& g, TimeNs done) {
  auto miss = [&] {
    ++g.deadline_misses;
    for (auto& member : g.members) {
      if (member.instance->state() == LifecycleState::kActive) ++member.instance->stats().deadline_misses;
    }
  };
  while (done > g.release + g.period_ns) {
    miss();
    g.Advance();
  }
  if (done > g.release) miss();
}

TimeNs Executor::Run(ClockKind clock, TimeNs end_ns, const StopSignal& stop, const Hooks& hooks) {
  return clock == ClockKind::kReal ? RunReal(end_ns, stop, hooks) : RunSim(end_ns, stop, hooks);
}

TimeNs Executor::RunSim(TimeNs end_ns, const StopSignal& stop, const Hooks& hooks) {
  TimeNs ran = 0;
  std::uint64_t iterations = 0;
  while (!groups_.empty()) {
    RateGroup* g = &groups_[0];
    for (auto& other : groups_) {
      if (other.release < g->release) g = &other;
    }
    const TimeNs release = g->release;
    if (end_ns > 0 && release >= end_ns) break;
    if (stop.Stopping()) break;
    if (hooks.before_tick) hooks.before_tick(release);
    RunTick(*g, release);
    g->Advance();
    ran = std::max(ran, release + g->period_ns);
    if ((++iterations & 1023) == 0 && hooks.progress) hooks.progress(release);
  }
  if (end_ns > 0 && !stop.Stopping()) ran = end_ns;
  return ran;
}

TimeNs Executor::RunReal(TimeNs end_ns, const StopSignal& stop, const Hooks& hooks) {
  const bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  const std::int64_t t0 = WallNs();
  std::vector<std::thread> threads;
  threads.reserve(groups_.size());
  for (std::size_t gi = 0; gi < groups_.size(); ++gi) {
    threads.emplace_back([this, gi, t0, end_ns, &stop, &hooks] { RunGroupReal(gi, t0, end_ns, stop, hooks); });
  }
  for (auto& t : threads) t.join();
  const TimeNs ran = WallNs() - t0;
  if (locked) (void)munlockall();
  if (realtime_scheduling_) {
    realtime_note_ = "SCHED_FIFO priority 80 on " + std::to_string(groups_.size()) + " rate-group thread(s)" +
                     (locked ? ", memory locked" : ", memory not locked");
  }
  return ran;
}

void Executor::RunGroupReal(std::size_t gi, std::int64_t t0, TimeNs end_ns, const StopSignal& stop,
                            const Hooks& hooks) {
  RateGroup& g = groups_[gi];
  if (g.arrival != nullptr) return RunArrivalGroup(g, t0, end_ns, stop);
  const bool leader = gi == 0;
  sched_param param{};
  param.sched_priority = 80;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  {
    std::lock_guard<std::mutex> guard(note_mutex_);
    if (rc != 0 && realtime_note_.empty()) {
      realtime_scheduling_ = false;
      realtime_note_ = std::string("real-time scheduling not permitted (") + std::strerror(rc) +
                       "); running with the default scheduler";
      spdlog::warn("{}", realtime_note_);
    }
  }
  std::uint64_t iterations = 0;
  while (true) {
    const TimeNs release = g.release;
    if (end_ns > 0 && release >= end_ns) break;
    if (stop.Stopping()) break;
    std::this_thread::sleep_until(std::chrono::steady_clock::time_point(std::chrono::nanoseconds(t0 + release)));
    const TimeNs now = WallNs() - t0;
    g.wake_latency_ns.Record(now - release);
    if (leader && hooks.before_tick) {
      std::unique_lock<std::shared_mutex> lock(tick_mutex_);
      hooks.before_tick(now);
    }
    {
      std::shared_lock<std::shared_mutex> lock(tick_mutex_);
      RunTick(g, now);
    }
    g.Advance();
    CountMisses(g, WallNs() - t0);
    if (leader && (++iterations & 255) == 0 && hooks.progress) hooks.progress(now);
  }
}

void Executor::RunArrivalGroup(RateGroup& g, std::int64_t t0, TimeNs end_ns, const StopSignal& stop) {
  // How long a wait lasts at most, so a stop is seen without a sample arriving.
  constexpr TimeNs kStopCheckNs = 50'000'000;
  std::uint64_t read_at_last_check = ~std::uint64_t{0};
  while (!stop.Stopping()) {
    TimeNs now = WallNs() - t0;
    if (end_ns > 0 && now >= end_ns) break;
    const TimeNs wait = end_ns > 0 ? std::min(kStopCheckNs, end_ns - now) : kStopCheckNs;
    if (!g.arrival->WaitUnread(wait)) continue;
    now = WallNs() - t0;
    {
      std::shared_lock<std::shared_mutex> lock(tick_mutex_);
      RunTick(g, now);
    }
    // Samples still waiting: a burst (each tick takes one), or an instance that takes nothing
    // (inactive, or not reading its trigger), which would spin on the sample. When nothing was
    // taken since the last such check, wait a fastest-group period, as a polled instance would.
    // (Only then is stats() called: never between an arrival and its tick.)
    if (g.arrival->HasUnread()) {
      const std::uint64_t read = g.arrival->stats().read;
      if (read == read_at_last_check) std::this_thread::sleep_for(std::chrono::nanoseconds(groups_[0].period_ns));
      read_at_last_check = read;
    }
  }
}

nlohmann::json Executor::Summary(ClockKind clock) const {
  nlohmann::json groups = nlohmann::json::array();
  for (const auto& g : groups_) {
    nlohmann::json members = nlohmann::json::array();
    for (const auto& member : g.members) members.push_back(member.instance->id());
    nlohmann::json gj = {
        {"rate_hz", g.rate_hz}, {"ticks", g.ticks}, {"deadline_misses", g.deadline_misses}, {"members", members}};
    if (g.arrival != nullptr) {
      gj["trigger"] = "arrival";
    } else if (clock == ClockKind::kReal) {
      gj["wake_latency_ns"] = LatencySummary(g.wake_latency_ns);
    }
    groups.push_back(gj);
  }
  return groups;
}

}  // namespace rsoi::framework
