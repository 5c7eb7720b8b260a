#pragma once
/// @file
/// One running instance: the component, the library that made it, the lifecycle state machine
/// and the exception barrier around every call into plugin code.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "exec/histogram.hpp"
#include "exec/relaxed.hpp"
#include "loader/library.hpp"
#include "manifest/manifest.hpp"

namespace rsoi::framework {

/// Written by the instance's rate-group thread; the counters may be read from any thread while it
/// runs (the live view), `last_error` only after the run.
struct InstanceStats {
  Relaxed<std::uint64_t> steps = 0;
  Relaxed<std::uint64_t> errors = 0;
  Relaxed<std::uint64_t> deadline_misses = 0;  ///< of the instance's rate group while it was active
  LatencyHistogram step_ns;
  std::string last_error;
  Relaxed<TimeNs> active_ns = 0;  ///< runtime time spent active (for the achieved rate)
};

class Instance {
 public:
  /// Called when an instance fails (after it has been put in its safe state).
  using FaultHandler = std::function<void(Instance&)>;

  Instance(const InstanceDecl& decl, const PluginInfo& plugin, LoadedComponent loaded);
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  const std::string& id() const { return id_; }
  /// Index in the manifest's instances (also of ValidatedDeployment::plugin_of and trigger_of).
  std::size_t index() const { return index_; }
  const std::string& plugin_name() const { return plugin_name_; }
  bool critical() const { return critical_; }
  LifecycleState state() const { return state_.get(); }
  Component& component() { return *loaded_.component; }
  InstanceStats& stats() { return stats_; }
  const InstanceStats& stats() const { return stats_; }
  void set_fault_handler(FaultHandler h) { on_fault_ = std::move(h); }

  // Lifecycle transitions; each returns true when the instance reached the target state. A
  // transition not allowed from the current state is refused (false) without calling the hook.
  bool Configure(const Config& config);
  bool Activate(TimeNs now);
  bool Deactivate(TimeNs now);
  bool Cleanup();
  /// Deactivates and cleans up as needed, then marks the instance finalized.
  void Finalize(TimeNs now);
  /// Runs one step when active; measures it; contains any exception.
  void Step();
  /// Calls OnSafeState (contained); used on faults and by a critical stop.
  void SafeState();
  /// How many times OnSafeState was called (the summary's "safe_states").
  std::uint64_t safe_states() const { return safe_states_.load(std::memory_order_relaxed); }

 private:
  enum class Hook { kConfigure, kActivate, kStep, kDeactivate, kCleanup };
  bool RunHook(Hook hook, const std::function<CallbackReturn()>& call);
  void Fail(const char* where, const std::string& what);

  std::string id_;
  std::size_t index_;
  std::string plugin_name_;
  bool critical_;
  LoadedComponent loaded_;
  Relaxed<LifecycleState> state_ = LifecycleState::kUnconfigured;  ///< read live from other threads
  InstanceStats stats_;
  TimeNs activated_at_ = 0;
  FaultHandler on_fault_;
  std::atomic<std::uint64_t> safe_states_{0};  ///< from a group's thread on a fault, or at shutdown
};

}  // namespace rsoi::framework
