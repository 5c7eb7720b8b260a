#pragma once
/// @file
/// Mode coordination: which instances are active in which mode, and how a mode change happens.

#include <cstdint>
#include <map>
#include <memory>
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

  const std::string& mode() const { return mode_; }
  const std::vector<Change>& changes() const { return changes_; }
  /// The report's "mode_changes".
  nlohmann::json ChangesSummary() const;

 private:
  struct Pending {
    msg::ModeCommand command;
    std::int64_t give_up_wall_ns = 0;
    std::map<std::string, msg::ModeAck> reports;  ///< by process
  };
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
};

}  // namespace rsoi::framework
