#pragma once
/// @file
/// Scoped, must-use status vocabulary shared by components and the runtime.

#include <cstdint>
#include <string_view>

namespace rsoi {

/// Result of a lifecycle hook (OnConfigure, OnActivate, ...). kFailure leaves the instance in its
/// previous state (the transition is refused); kError moves it to `error`.
enum class [[nodiscard]] CallbackReturn : std::uint8_t{kSuccess, kFailure, kError};

/// Result of one step. kError moves the instance to `error` and calls its safe-state hook.
enum class [[nodiscard]] StepResult : std::uint8_t{kOk, kError};

/// Freshness of an input after Read(), in the spirit of RTT's FlowStatus.
enum class [[nodiscard]] ReadStatus : std::uint8_t{
    kNoData,  ///< nothing was ever received (or the port is not connected)
    kOld,     ///< no new sample since the last read; value() is the previous sample
    kNew,     ///< a new sample was read into value()
    kStale,   ///< the held sample is older than the connection's max_age; go to safe behaviour
};

/// Lifecycle states, as in ROS 2 managed nodes, plus `error`.
enum class LifecycleState : std::uint8_t { kUnconfigured, kInactive, kActive, kFinalized, kError };

enum class LogLevel : std::uint8_t { kDebug, kInfo, kWarn, kError };

constexpr std::string_view ToString(ReadStatus s) {
  switch (s) {
    case ReadStatus::kNoData:
      return "no_data";
    case ReadStatus::kOld:
      return "old";
    case ReadStatus::kNew:
      return "new";
    case ReadStatus::kStale:
      return "stale";
  }
  return "?";
}

constexpr std::string_view ToString(LifecycleState s) {
  switch (s) {
    case LifecycleState::kUnconfigured:
      return "unconfigured";
    case LifecycleState::kInactive:
      return "inactive";
    case LifecycleState::kActive:
      return "active";
    case LifecycleState::kFinalized:
      return "finalized";
    case LifecycleState::kError:
      return "error";
  }
  return "?";
}

/// True when a read gave the component a usable, fresh sample.
constexpr bool IsFresh(ReadStatus s) { return s == ReadStatus::kNew || s == ReadStatus::kOld; }

}  // namespace rsoi
