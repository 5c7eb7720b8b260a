#pragma once
/// @file
/// A deployment built from a validated manifest: libraries loaded, instances created and wired,
/// rate groups ordered; Run() executes it under the manifest's clock and Summary() reports.

#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "exec/histogram.hpp"
#include "exec/instance.hpp"
#include "manifest/manifest.hpp"
#include "record/recorder.hpp"
#include "rsoi/msg/mode.hpp"
#include "transport/intra/channel.hpp"
#include "transport/ros2/ros2_transport.hpp"
#include "transport/transport.hpp"

namespace rsoi::framework {

class ProgressLine;

struct RunOptions {
  std::string output_dir;            ///< "" -> manifest outputs.dir -> "out/<name>"
  std::optional<double> duration_s;  ///< overrides the manifest
  bool progress = true;              ///< print progress on stderr for long runs
  /// Where progress goes when set (a terminal: one line redrawn in place); else one log line per
  /// report. Not owned; outlives the run.
  ProgressLine* progress_line = nullptr;
  bool write_summary = true;  ///< write <output_dir>/summary.json
  /// Run only the instances of this process ("" : all; refused when the manifest names several).
  std::string process;
  std::optional<int> domain_id;          ///< overrides the manifest's domain_id
  std::optional<std::string> partition;  ///< overrides the manifest's partition
  /// Record every output port that feeds a connection to this MCAP file (`rsoi run --record`).
  std::optional<RecordOptions> record;
};

/// Exit codes of `rsoi run`.
enum class ExitCode : int { kOk = 0, kSetup = 1, kUsage = 2, kCriticalFault = 3 };

class Deployment final : public rsoi::detail::RuntimeServices {
 public:
  /// Loads and wires everything. Throws SetupError (or LoadError) with one message per problem.
  static std::unique_ptr<Deployment> Create(ValidatedDeployment validated, RunOptions options);
  ~Deployment() override;

  /// Configures and activates, runs until the duration ends, a critical fault or RequestStop(),
  /// then deactivates and cleans up everything. Returns the process exit code.
  ExitCode Run();
  /// Safe to call from a signal handler.
  void RequestStop() { stop_requested_.store(true, std::memory_order_relaxed); }

  nlohmann::json Summary() const;
  std::string SummaryText() const;
  const std::string& output_dir() const { return output_dir_; }
  const std::vector<std::unique_ptr<Instance>>& instances() const { return instances_; }
  Instance* FindInstance(std::string_view id) const;
  /// The intra-process channel of a connection (both ends local and "intra").
  const IntraChannel& channel(std::size_t connection) const { return *channels_[connection]; }
  /// The process this deployment runs ("" for the whole manifest).
  const std::string& process() const { return options_.process; }

  // RuntimeServices
  void Log(const std::string& instance_id, LogLevel level, std::string_view message) override;
  std::string OutputDirectory() const override { return output_dir_; }
  std::vector<std::string> DataDirectories() const override { return data_dirs_; }

 private:
  struct Member {
    Instance* instance;
    std::size_t index;                       ///< in the manifest's instances
    IntraChannel* trigger = nullptr;         ///< on_input: runs only when this has unread samples
    RemoteReader* remote_trigger = nullptr;  ///< on_input of an input fed from another process
    bool Triggered() const {
      return (trigger == nullptr || trigger->HasUnread()) && (remote_trigger == nullptr || remote_trigger->HasUnread());
    }
  };
  struct RateGroup {
    double rate_hz = 0;
    TimeNs period_ns = 0;
    std::int64_t tick = 0;               ///< index of the next tick
    TimeNs release = 0;                  ///< its release time
    TimeNs now = 0;                      ///< time of the current tick, seen by the members
    std::vector<Member> members;         ///< in topological order
    std::vector<IntraChannel*> delayed;  ///< delayed channels written by members
    std::uint64_t ticks = 0;
    std::uint64_t deadline_misses = 0;
    LatencyHistogram wake_latency_ns;  ///< real clock: tick start minus its release time
    TimeNs Release() const { return release; }
    /// Moves to the next tick. Release times are rounded from the exact rate, so no drift
    /// accumulates (k / 30 Hz lands on whole milliseconds where k * 33333333 ns would not).
    void Advance() {
      ++tick;
      release = static_cast<TimeNs>(std::llround(static_cast<double>(tick) * 1e9 / rate_hz));
    }
  };
  struct ModeRecord {
    TimeNs at = 0;
    msg::ModeAck ack;
  };
  class RuntimeComponent;
  /// A mode request issued from this process, acknowledged once every process has reported.
  struct PendingMode {
    msg::ModeCommand command;
    std::int64_t give_up_wall_ns = 0;
    std::map<std::string, msg::ModeAck> reports;  ///< by process
  };

  explicit Deployment(ValidatedDeployment validated, RunOptions options);
  void Load();
  void Wire();
  void BuildGroups();
  std::size_t GroupFor(double rate_hz);
  std::size_t GroupOf(std::size_t instance);
  bool InMode(std::size_t instance, const std::string& mode) const;
  bool Start();
  void RunLoop();
  void RunSim();
  void RunReal();
  void RunGroupReal(std::size_t group, std::int64_t t0_wall_ns);
  void CountMisses(RateGroup& g, TimeNs done);
  void RunTick(RateGroup& g, TimeNs now);
  void ApplyModeEvents(TimeNs now);
  void ChangeMode(const std::string& mode, std::uint64_t request_id, TimeNs now);
  msg::ModeAck ApplyMode(const std::string& mode, std::uint64_t request_id, TimeNs now);
  void ExchangeModes(TimeNs now);
  void WireRemote(const ConnectionDecl& c, bool from_local, bool to_local);
  bool Local(std::size_t instance) const { return instances_[instance] != nullptr; }
  bool LocalEnd(const Endpoint& e, const Endpoint& other) const;
  void Shutdown(TimeNs now);
  void Progress(TimeNs now, bool force);
  void WriteSummary() const;
  void SetUpRecording();
  void WireRos2();
  nlohmann::json Ros2Summary() const;

  ValidatedDeployment v_;
  RunOptions options_;
  std::string output_dir_;
  std::vector<std::string> data_dirs_;
  TimeNs end_ns_ = 0;                                      ///< 0: until stopped
  std::vector<std::shared_ptr<PluginLibrary>> libraries_;  // outlive channels and components
  std::vector<std::unique_ptr<Instance>> instances_;
  std::unique_ptr<RuntimeComponent> runtime_;
  std::unique_ptr<RemoteTransport> transport_;  // before every remote end, destroyed after them
  std::vector<std::unique_ptr<RemoteWriter>> remote_writers_;
  std::map<std::string, RemoteWriter*> writer_by_port_topic_;  // "inst.port@topic"
  std::vector<std::unique_ptr<RemoteReader>> remote_readers_;
  std::vector<RemoteWriter*> remote_writer_of_;  // per connection (nullptr: none here)
  std::vector<RemoteReader*> remote_reader_of_;  // per connection (nullptr: none here)
  std::unique_ptr<ModeBus> mode_bus_;
  int ros2_domain_ = 0;
  std::unique_ptr<Ros2Transport> ros2_;  // the ROS 2 endpoints (`ros2`): before their ends, destroyed after
  std::vector<std::unique_ptr<RemoteWriter>> ros2_writers_;  // per /ros2 entry (nullptr: input, or not here)
  std::vector<std::unique_ptr<RemoteReader>> ros2_readers_;  // per /ros2 entry (nullptr: output, or not here)
  bool record_critical_ = false;
  std::string record_path_;
  std::unique_ptr<Recorder> recorder_;  // its taps are writers of instances' ports: destroyed after them
  std::vector<std::string> processes_;  // every process of the manifest
  std::vector<PendingMode> pending_modes_;
  std::uint64_t mode_requests_ = 0;
  std::uint64_t mode_acks_ = 0;
  std::vector<std::unique_ptr<IntraChannel>> channels_;  // per connection (nullptr: not intra here)
  std::vector<std::size_t> group_of_;                    // per instance
  std::vector<RateGroup> groups_;
  TimeNs now_ = 0;  ///< the runtime's own clock reading (mode acks)
  std::string mode_;
  std::size_t next_schedule_ = 0;
  std::vector<ModeRecord> mode_changes_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> critical_stop_{false};
  std::shared_mutex mode_mutex_;  ///< real clock: ticks shared, mode changes exclusive
  std::mutex report_mutex_;       ///< stop reason and scheduling notes, written from group threads
  std::string stop_reason_ = "completed";
  ExitCode exit_code_ = ExitCode::kOk;
  double wall_s_ = 0;
  TimeNs ran_ns_ = 0;
  std::int64_t last_progress_wall_ns_ = 0;
  std::int64_t start_wall_ns_ = 0;
  std::int64_t loop_start_wall_ns_ = 0;  ///< after configure and activate: the ETA's reference
  bool realtime_scheduling_ = true;
  std::string realtime_note_;
};

/// Deterministic per-instance seed from the manifest seed and the instance id.
std::uint64_t DeriveSeed(std::uint64_t manifest_seed, std::string_view instance_id);

}  // namespace rsoi::framework
