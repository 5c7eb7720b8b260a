#pragma once
/// @file
/// The runtime's wall clock: steady (never jumps), in nanoseconds.

#include <chrono>
#include <cstdint>

namespace rsoi::framework {

/// Nanoseconds of std::chrono::steady_clock: for release times, deadlines, timeouts and speed.
inline std::int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace rsoi::framework
