#pragma once
/// @file
/// A deployment built from a validated manifest: this process's instances loaded, wired and put
/// in rate groups; Run() takes them through their lifecycle under the manifest's clock and
/// reports. The parts, each in its own file of framework/exec/:
///   local_instances  the instances this process runs (dense) and their libraries
///   wiring           channels, DDS and ROS 2 ends of every connection and endpoint here
///   executor         rate groups, the sim and real clock loops, deadline accounting
///   modes            which instances run in which mode; mode changes, across processes too
///   recording        the MCAP recorder's taps
///   run_report       how the run ended; summary.json and the printed table
///   serve/live_view  the live view (`--serve`): the page and the Foxglove WebSocket
///   instance         one instance's lifecycle and the exception barrier around plugin code

#include <atomic>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "exec/executor.hpp"
#include "exec/instance.hpp"
#include "exec/local_instances.hpp"
#include "exec/modes.hpp"
#include "exec/peer_barrier.hpp"
#include "exec/recording.hpp"
#include "exec/run_options.hpp"
#include "exec/run_report.hpp"
#include "exec/wiring.hpp"
#include "manifest/manifest.hpp"
#include "serve/live_view.hpp"

namespace rsoi::framework {

class Deployment final : public rsoi::detail::RuntimeServices {
 public:
  /// Loads and wires everything. Throws SetupError (or LoadError) with one message per problem.
  static std::unique_ptr<Deployment> Create(ValidatedDeployment validated, RunOptions options);
  ~Deployment() override;
  Deployment(const Deployment&) = delete;
  Deployment& operator=(const Deployment&) = delete;

  /// Configures and activates, runs until the duration ends, a critical fault or RequestStop(),
  /// then deactivates and cleans up everything. On a critical fault every local instance gets
  /// OnSafeState first. Returns the process exit code: stopped by RequestStop(), kOk; by
  /// RequestStop(SIGINT) or (SIGTERM), 130 or 143 as a shell reports a process the signal ended.
  ExitCode Run();
  /// Ends the run at the next tick boundary; `signal_number` is the signal that asked (0: none).
  /// Safe to call from a signal handler.
  void RequestStop(int signal_number = 0) {
    stop_signal_number_.store(signal_number, std::memory_order_relaxed);
    stop_.requested.store(true, std::memory_order_relaxed);
  }

  nlohmann::json Summary() const;
  std::string SummaryText() const { return framework::SummaryText(Summary()); }
  const std::string& output_dir() const { return output_dir_; }
  /// This process's instances, in manifest order.
  const std::vector<std::unique_ptr<Instance>>& instances() const { return local_.list(); }
  /// nullptr when no instance of this process has this id.
  Instance* FindInstance(std::string_view id) const { return local_.Find(id); }
  /// The intra-process channel of a connection (both ends local and "intra").
  const IntraChannel& channel(std::size_t connection) const { return *wiring_->channel(connection); }
  /// The process this deployment runs ("" for the whole manifest).
  const std::string& process() const { return options_.process; }
  /// The live view (nullptr: not served).
  const LiveView* live_view() const { return live_.get(); }

  // RuntimeServices
  void Log(const std::string& instance_id, LogLevel level, std::string_view message) override;
  std::string OutputDirectory() const override { return output_dir_; }
  std::vector<std::string> DataDirectories() const override { return data_dirs_; }

 private:
  Deployment(ValidatedDeployment validated, RunOptions options);
  bool Start();
  void Shutdown(TimeNs now);
  void Progress(TimeNs now, bool force);
  void CriticalStop(std::string reason);
  void StartLiveView();

  ValidatedDeployment v_;
  RunOptions options_;
  std::string output_dir_;
  std::vector<std::string> data_dirs_;
  TimeNs end_ns_ = 0;  ///< 0: until stopped
  // Destroyed in reverse: the executor's pointers, the recorder (its slots hold values the
  // plugins made), the wiring (channels, ends, transports) after the components bound to it —
  // the destructor destroys those first — and the libraries last, with local_.
  LocalInstances local_;
  std::unique_ptr<ModeCoordinator> modes_;
  std::unique_ptr<Wiring> wiring_;
  Recording recording_;
  std::unique_ptr<Executor> executor_;
  std::unique_ptr<PeerBarrier> peers_;  ///< a split deployment's start (nullptr: one process)
  std::atomic<TimeNs> live_now_{0};     ///< the runtime's time, for the live view
  std::unique_ptr<LiveView> live_;      ///< stopped before the components go, destroyed after them
  StopSignal stop_;
  std::atomic<int> stop_signal_number_{0};
  RunOutcome outcome_;
  std::int64_t last_progress_wall_ns_ = 0;
  std::int64_t start_wall_ns_ = 0;
  std::int64_t loop_start_wall_ns_ = 0;  ///< after configure and activate: the ETA's reference
};

}  // namespace rsoi::framework
