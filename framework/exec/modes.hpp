#pragma once
/// @file
/// Mode coordination: which instances are active in which mode, and how a mode change happens.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "exec/local_instances.hpp"
#include "exec/runtime_ports.hpp"
#include "transport/transport.hpp"

namespace rsoi::framework {

/// The manifest's modes at run time. An instance named by a mode's set is active in that mode
/// only; one named by none always runs. Changes come from the schedule (each process follows it
/// on its own clock) and from ModeCommands on `runtime.mode_command`: applied here, or — in a
/// deployment split over processes — announced on the mode bus, applied by every process when
/// it hears it, and acknowledged on `runtime.mode_ack` once every process reported its part (or
/// after 2 s, naming who did not).
class ModeCoordinator {
 public:
  struct Change {
    TimeNs at = 0;
    msg::ModeAck ack;
  };

  ModeCoordinator(const ValidatedDeployment& v, const LocalInstances& local, std::string process);
  ModeCoordinator(const ModeCoordinator&) = delete;
  ModeCoordinator& operator=(const ModeCoordinator&) = delete;

  /// The runtime's own ports, wired like an instance's.
  RuntimePorts& ports() { return ports_; }
  /// After wiring: the bus of a split deployment (nullptr: this process decides alone), the order
  /// to activate instances in, and the services of the runtime's ports.
  void Attach(std::unique_ptr<ModeBus> bus, std::vector<Instance*> order, rsoi::detail::RuntimeServices* services);

  bool InMode(std::size_t manifest_index, const std::string& mode) const;
  /// Activates the start mode's instances; false when one did not activate.
  bool ActivateStartMode();
  /// Before a tick: the schedule, new commands and the bus's traffic.
  void BeforeTick(TimeNs now);
  /// A mode command from outside the rate groups (the live view's buttons, a Foxglove client),
  /// handled like one on `runtime.mode_command` at the next tick that finds the inbox free (the
  /// tick only tries the lock, so it never waits for the caller). Any thread. Returns the
  /// request id its ModeAck will carry.
  std::uint64_t Submit(const std::string& mode);
  static constexpr std::uint64_t kExternalRequestIds = 1'000'000'000'000;

  /// The tick's thread (or after the run).
  const std::string& mode() const { return mode_; }
  /// The current mode, readable from any thread while the run goes on ("" before the start).
  std::string LiveMode() const {
    const std::string* m = live_mode_.load(std::memory_order_acquire);
    return m ? *m : std::string();
  }
  const std::vector<Change>& changes() const { return changes_; }
  /// The report's "mode_changes".
  nlohmann::json ChangesSummary() const;

 private:
  struct Pending {
    msg::ModeCommand command;
    std::int64_t give_up_wall_ns = 0;
    std::map<std::string, msg::ModeAck> reports;  ///< by process
  };
  void Handle(const msg::ModeCommand& cmd, TimeNs now);
  void ChangeTo(const std::string& mode, std::uint64_t request_id, TimeNs now);
  msg::ModeAck Apply(const std::string& mode, std::uint64_t request_id, TimeNs now);
  void Exchange(TimeNs now);

  const ValidatedDeployment& v_;
  const LocalInstances& local_;
  std::string process_;
  std::vector<std::string> processes_;  // every process of the manifest
  RuntimePorts ports_;
  std::unique_ptr<ModeBus> bus_;
  std::vector<Instance*> order_;
  TimeNs now_ = 0;  ///< the runtime ports' clock (mode acks)
  std::string mode_;
  std::size_t next_schedule_ = 0;
  std::vector<Pending> pending_;
  std::uint64_t requests_ = 0;
  std::uint64_t acks_ = 0;
  std::vector<Change> changes_;
  std::atomic<const std::string*> live_mode_{nullptr};  ///< a key of the manifest's mode sets
  std::mutex inbox_mutex_;
  std::vector<msg::ModeCommand> inbox_;  ///< under inbox_mutex_
  std::vector<msg::ModeCommand> taken_;  ///< the tick's, swapped with inbox_
  std::atomic<std::uint64_t> submitted_{0};
};

}  // namespace rsoi::framework
