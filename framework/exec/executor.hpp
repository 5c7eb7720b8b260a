#pragma once
/// @file
/// The rate-group executor: this process's instances in rate groups, run under the sim or the
/// real clock.

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "exec/histogram.hpp"
#include "exec/local_instances.hpp"
#include "exec/wiring.hpp"

namespace rsoi::framework {

/// Why a run stops early: a stop request (a signal, RequestStop) or a critical fault. Set from any
/// thread, read by every group's loop between ticks.
struct StopSignal {
  std::atomic<bool> requested{false};
  std::atomic<bool> critical{false};
  bool Stopping() const { return requested.load(std::memory_order_relaxed) || critical.load(); }
};

/// Groups the local instances by rate: a periodic instance in the group of its rate, an on_input
/// instance in the group of the periodic instance that drives its trigger (following chains of
/// on_input instances; the fastest group when none does). Each group runs its members in
/// topological order of its undelayed intra connections, then commits its delayed channels.
/// - sim clock: one thread, the group with the earliest release next (ties: the faster group);
/// - real clock: one thread per group sleeping to absolute deadlines (SCHED_FIFO 80 when
///   permitted, memory locked), so a slow group never delays a fast one; a tick that ends after
///   the next release is a deadline miss and releases already passed are skipped, not bursted.
///   An on_input instance whose trigger comes from another process (a dds or ROS 2 input), and
///   the on_input instances it drives, form an arrival group instead: its thread blocks in the
///   reader (RemoteReader::WaitUnread) and ticks as soon as a sample arrives, once per sample
///   while samples wait, so a queue connection is consumed at the writer's rate whatever the
///   rates of this process. (Under the sim clock such instances stay in the fastest group,
///   polled on its ticks, so a run stays a pure function of its inputs.)
class Executor {
 public:
  struct Member {
    Instance* instance;
    IntraChannel* trigger = nullptr;         ///< on_input: runs only when this has unread samples
    RemoteReader* remote_trigger = nullptr;  ///< on_input of an input fed from another process
    bool Triggered() const {
      return (trigger == nullptr || trigger->HasUnread()) && (remote_trigger == nullptr || remote_trigger->HasUnread());
    }
  };
  struct RateGroup {
    double rate_hz = 0;               ///< 0: an arrival group
    RemoteReader* arrival = nullptr;  ///< an arrival group's reader (real clock)
    TimeNs period_ns = 0;
    std::int64_t tick = 0;               ///< index of the next tick
    TimeNs release = 0;                  ///< its release time
    TimeNs now = 0;                      ///< time of the current tick, seen by the members
    std::vector<Member> members;         ///< in topological order
    std::vector<IntraChannel*> delayed;  ///< delayed channels written by members
    std::uint64_t ticks = 0;
    std::uint64_t deadline_misses = 0;
    LatencyHistogram wake_latency_ns;  ///< real clock: tick start minus its release time
    /// Moves to the next tick. Release times are rounded from the exact rate, so no drift
    /// accumulates (k / 30 Hz lands on whole milliseconds where k * 33333333 ns would not).
    void Advance() {
      ++tick;
      release = static_cast<TimeNs>(std::llround(static_cast<double>(tick) * 1e9 / rate_hz));
    }
  };
  /// What the executor calls besides the instances. `before_tick` runs before a tick of the
  /// fastest group (sim clock: of any group) with no other group ticking (mode changes);
  /// `progress` now and then from the fastest group's thread.
  struct Hooks {
    std::function<void(TimeNs)> before_tick;
    std::function<void(TimeNs)> progress;
  };

  /// Builds the groups and gives every member its clock, period, seed and `services`.
  Executor(const ValidatedDeployment& v, const LocalInstances& local, const Wiring& wiring,
           rsoi::detail::RuntimeServices* services);

  /// Runs until `end_ns` (0: until stopped) or `stop`. Returns the runtime time covered.
  TimeNs Run(ClockKind clock, TimeNs end_ns, const StopSignal& stop, const Hooks& hooks);

  const std::vector<RateGroup>& groups() const { return groups_; }
  /// The local instances group by group, each in its group's order (activation order).
  std::vector<Instance*> Order() const;
  /// Real clock: whether SCHED_FIFO was granted, and what the report says about it.
  bool realtime_scheduling() const { return realtime_scheduling_; }
  const std::string& realtime_note() const { return realtime_note_; }
  /// The report's "rate_groups".
  nlohmann::json Summary(ClockKind clock) const;

 private:
  std::size_t GroupFor(double rate_hz);
  std::size_t ArrivalGroupFor(RemoteReader* reader);
  std::size_t GroupOf(std::size_t manifest_index, const Wiring& wiring);
  void RunTick(RateGroup& g, TimeNs now);
  void CountMisses(RateGroup& g, TimeNs done);
  TimeNs RunSim(TimeNs end_ns, const StopSignal& stop, const Hooks& hooks);
  TimeNs RunReal(TimeNs end_ns, const StopSignal& stop, const Hooks& hooks);
  void RunGroupReal(std::size_t group, std::int64_t t0_wall_ns, TimeNs end_ns, const StopSignal& stop,
                    const Hooks& hooks);
  void RunArrivalGroup(RateGroup& g, std::int64_t t0_wall_ns, TimeNs end_ns, const StopSignal& stop);

  const ValidatedDeployment& v_;
  const LocalInstances& local_;
  std::vector<RateGroup> groups_;
  std::shared_mutex tick_mutex_;  ///< real clock: ticks shared, before_tick exclusive
  std::mutex note_mutex_;         ///< the scheduling note, written from group threads
  bool realtime_scheduling_ = true;
  std::string realtime_note_;
};

/// Deterministic per-instance seed from the manifest seed and the instance id.
std::uint64_t DeriveSeed(std::uint64_t manifest_seed, std::string_view instance_id);

}  // namespace rsoi::framework
