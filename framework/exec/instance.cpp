#include "exec/instance.hpp"

#include <chrono>

#include <spdlog/spdlog.h>

namespace rsoi::framework {

using rsoi::detail::ComponentAccess;

Instance::Instance(const InstanceDecl& decl, const PluginInfo& plugin, LoadedComponent loaded)
    : id_(decl.id),
      index_(decl.index),
      plugin_name_(plugin.name),
      critical_(decl.critical),
      loaded_(std::move(loaded)) {}

Instance::~Instance() = default;

void Instance::Fail(const char* where, const std::string& what) {
  ++stats_.errors;
  stats_.last_error = std::string(where) + ": " + what;
  state_ = LifecycleState::kError;
  ComponentAccess::SetState(*loaded_.component, state_.get());
  const bool running = std::string_view(where) == "OnStep";
  spdlog::error("instance '{}' ({}) failed in {}: {}; it is now in state error{}", id_, plugin_name_, where, what,
                critical_ ? "; it is critical: stopping the deployment"
                : running ? "; the rest keeps running"
                          : "");
  SafeState();
  if (on_fault_) on_fault_(*this);
}

void Instance::SafeState() {
  safe_states_.fetch_add(1, std::memory_order_relaxed);
  try {
    ComponentAccess::SafeState(*loaded_.component);
  } catch (const std::exception& e) {
    spdlog::error("instance '{}' ({}): OnSafeState threw: {}", id_, plugin_name_, e.what());
  } catch (...) {
    spdlog::error("instance '{}' ({}): OnSafeState threw a non-standard exception", id_, plugin_name_);
  }
}

bool Instance::RunHook(Hook hook, const std::function<CallbackReturn()>& call) {
  static constexpr const char* kNames[] = {"OnConfigure", "OnActivate", "OnStep", "OnDeactivate", "OnCleanup"};
  const char* name = kNames[static_cast<int>(hook)];
  CallbackReturn r;
  try {
    r = call();
  } catch (const std::exception& e) {
    Fail(name, e.what());
    return false;
  } catch (...) {
    Fail(name, "a non-standard exception");
    return false;
  }
  if (r == CallbackReturn::kError) {
    Fail(name, "returned kError");
    return false;
  }
  if (r == CallbackReturn::kFailure) {
    spdlog::warn("instance '{}' ({}): {} refused the transition; it stays {}", id_, plugin_name_, name,
                 ToString(state_.get()));
    return false;
  }
  return true;
}

bool Instance::Configure(const Config& config) {
  if (state_ != LifecycleState::kUnconfigured) return false;
  if (!RunHook(Hook::kConfigure, [&] { return ComponentAccess::Configure(*loaded_.component, config); })) return false;
  state_ = LifecycleState::kInactive;
  ComponentAccess::SetState(*loaded_.component, state_.get());
  return true;
}

bool Instance::Activate(TimeNs now) {
  if (state_ != LifecycleState::kInactive) return false;
  if (!RunHook(Hook::kActivate, [&] { return ComponentAccess::Activate(*loaded_.component); })) return false;
  state_ = LifecycleState::kActive;
  ComponentAccess::SetState(*loaded_.component, state_.get());
  activated_at_ = now;
  return true;
}

bool Instance::Deactivate(TimeNs now) {
  if (state_ != LifecycleState::kActive) return false;
  stats_.active_ns += now - activated_at_;
  if (!RunHook(Hook::kDeactivate, [&] { return ComponentAccess::Deactivate(*loaded_.component); })) return false;
  state_ = LifecycleState::kInactive;
  ComponentAccess::SetState(*loaded_.component, state_.get());
  return true;
}

bool Instance::Cleanup() {
  if (state_ != LifecycleState::kInactive) return false;
  if (!RunHook(Hook::kCleanup, [&] { return ComponentAccess::Cleanup(*loaded_.component); })) return false;
  state_ = LifecycleState::kUnconfigured;
  ComponentAccess::SetState(*loaded_.component, state_.get());
  return true;
}

void Instance::Finalize(TimeNs now) {
  if (state_ == LifecycleState::kActive) (void)Deactivate(now);
  if (state_ == LifecycleState::kInactive) (void)Cleanup();
  if (state_ == LifecycleState::kUnconfigured) {
    state_ = LifecycleState::kFinalized;
    ComponentAccess::SetState(*loaded_.component, state_.get());
  }
}

void Instance::Step() {
  if (state_ != LifecycleState::kActive) return;
  const auto t0 = std::chrono::steady_clock::now();
  StepResult r;
  try {
    r = ComponentAccess::Step(*loaded_.component);
  } catch (const std::exception& e) {
    Fail("OnStep", e.what());
    return;
  } catch (...) {
    Fail("OnStep", "a non-standard exception");
    return;
  }
  const auto t1 = std::chrono::steady_clock::now();
  ++stats_.steps;
  stats_.step_ns.Record(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
  if (r == StepResult::kError) Fail("OnStep", "returned kError");
}

}  // namespace rsoi::framework
