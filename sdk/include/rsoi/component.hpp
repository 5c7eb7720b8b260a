#pragma once
/// @file
/// The component base class. The runtime owns the public entry points (lifecycle transitions,
/// stepping, exception barriers, timing); a plugin overrides the protected hooks.
///
/// Lifecycle (ROS 2 managed nodes): unconfigured -configure-> inactive -activate-> active
/// -deactivate-> inactive -cleanup-> unconfigured -> finalized, plus error. OnStep is called only
/// while active. An exception from any hook moves the instance to `error` and calls OnSafeState.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rsoi/config.hpp"
#include "rsoi/export.hpp"
#include "rsoi/ports.hpp"
#include "rsoi/status.hpp"
#include "rsoi/time.hpp"

namespace rsoi {

namespace detail {
/// Implemented by the runtime; what a component may ask of it.
class RSOI_EXPORT RuntimeServices {
 public:
  virtual ~RuntimeServices();
  virtual void Log(const std::string& instance_id, LogLevel level, std::string_view message) = 0;
  virtual std::string OutputDirectory() const = 0;
  /// Where relative data files named in configs are looked for, in order.
  virtual std::vector<std::string> DataDirectories() const = 0;
};
struct ComponentAccess;
}  // namespace detail

class RSOI_EXPORT Component {
 public:
  Component();
  virtual ~Component();
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  /// Every declared port, in declaration order.
  const std::vector<std::unique_ptr<PortBase>>& ports() const { return ports_; }
  /// The port called `name`, or nullptr.
  PortBase* FindPort(std::string_view name) const;

  /// The instance id given in the deployment manifest ("" before the runtime names it).
  const std::string& instance_id() const { return instance_id_; }
  LifecycleState state() const { return state_; }

 protected:
  /// Declares an input of message type T. Duplicate or empty names throw std::invalid_argument.
  template <Message T>
  InputPort<T>& DeclareInput(std::string name, PortOptions options = {}) {
    return Add<InputPort<T>>(
        MakeSpec(std::move(name), PortDirection::kInput, T::kTypeName, T::kTypeVersion, std::move(options)));
  }
  /// Declares an input that accepts any message type.
  AnyInputPort& DeclareAnyInput(std::string name, PortOptions options = {});
  /// Declares an output of message type T.
  template <Message T>
  OutputPort<T>& DeclareOutput(std::string name, PortOptions options = {}) {
    options.required = false;
    return Add<OutputPort<T>>(
        MakeSpec(std::move(name), PortDirection::kOutput, T::kTypeName, T::kTypeVersion, std::move(options)));
  }

  // ---- hooks ----------------------------------------------------------------------------------
  /// Read and check the configuration; allocate what the step needs. Throwing ConfigError gives
  /// the user a message that points into the manifest.
  virtual CallbackReturn OnConfigure(const Config& config);
  virtual CallbackReturn OnActivate();
  /// One tick. Read inputs, compute, write outputs. Should not allocate when real-time.
  virtual StepResult OnStep() = 0;
  virtual CallbackReturn OnDeactivate();
  virtual CallbackReturn OnCleanup();
  /// Put the device in its safe state (hold position, zero force). The runtime calls it when this
  /// instance fails (a hook threw or returned kError) and, on every instance of the process, when
  /// a critical instance fails. It is not called when inputs go stale: Read() reports kStale and
  /// the component itself must then behave safely in OnStep (a robot holds still and commands no
  /// force) — the conformance suite's `stale_inputs` check holds every robot to that. Must not
  /// throw.
  virtual void OnSafeState();

  // ---- services -------------------------------------------------------------------------------
  /// Runtime time of the current tick (virtual under the `sim` clock).
  TimeNs Now() const { return *now_; }
  /// The trigger period (0 for on_input instances).
  TimeNs period() const { return period_ns_; }
  double dt() const { return ToSeconds(period_ns_); }
  /// Deterministic per-instance seed derived from the manifest's seed and the instance id.
  std::uint64_t seed() const { return seed_; }
  /// A path for an artefact inside the deployment's output directory.
  std::string OutputPath(std::string_view file_name) const;
  /// Resolves a data file named in a config (a phantom, a calibration): an absolute path as it
  /// is; a relative one against the manifest's directory, the working directory, RSOI_DATA_PATH
  /// and the installed share/rsoi, in that order. Throws std::runtime_error naming every place
  /// searched when none has it.
  std::string FindDataFile(std::string_view path) const;
  void Log(LogLevel level, std::string_view message) const;

 private:
  friend struct detail::ComponentAccess;
  static PortSpec MakeSpec(std::string name, PortDirection dir, std::string_view type, int version,
                           PortOptions options);
  void CheckNewPortName(const std::string& name) const;
  template <class P>
  P& Add(PortSpec spec) {
    CheckNewPortName(spec.name);
    auto port = std::make_unique<P>(std::move(spec));
    P& ref = *port;
    detail::PortAccess::SetClock(ref, now_);
    ports_.push_back(std::move(port));
    return ref;
  }

  std::vector<std::unique_ptr<PortBase>> ports_;
  std::string instance_id_;
  detail::RuntimeServices* services_ = nullptr;
  const TimeNs* now_;
  TimeNs period_ns_ = 0;
  std::uint64_t seed_ = 0;
  LifecycleState state_ = LifecycleState::kUnconfigured;
};

namespace detail {
/// The runtime's access to a component: wiring and hook calls. Not for plugin code.
struct RSOI_EXPORT ComponentAccess {
  static void Setup(Component& c, std::string instance_id, RuntimeServices* services, const TimeNs* now,
                    TimeNs period_ns, std::uint64_t seed);
  static void SetState(Component& c, LifecycleState s) { c.state_ = s; }
  static CallbackReturn Configure(Component& c, const Config& config) { return c.OnConfigure(config); }
  static CallbackReturn Activate(Component& c) { return c.OnActivate(); }
  static StepResult Step(Component& c) { return c.OnStep(); }
  static CallbackReturn Deactivate(Component& c) { return c.OnDeactivate(); }
  static CallbackReturn Cleanup(Component& c) { return c.OnCleanup(); }
  static void SafeState(Component& c) { c.OnSafeState(); }
};
}  // namespace detail

}  // namespace rsoi
