#pragma once
/// @file
/// Counted, rate-limited rejection of non-finite input samples. The guard never logs itself: it
/// says when a log line is due (first rejection, then at most once per interval), so the caller
/// decides how to log without allocating on every bad sample.

#include <cstdint>

#include "rsoi/time.hpp"

namespace rsoi::estimation {

class NonFiniteGuard {
 public:
  void Configure(TimeNs log_interval) { interval_ = log_interval; }
  void Reset() {
    rejected_ = 0;
    logged_ = 0;
    has_logged_ = false;
  }
  /// Counts one rejected sample at `now`; true when a log line is due.
  bool Reject(TimeNs now) {
    ++rejected_;
    if (has_logged_ && now - last_log_ < interval_) return false;
    has_logged_ = true;
    last_log_ = now;
    ++logged_;
    return true;
  }
  std::uint64_t rejected() const { return rejected_; }
  std::uint64_t log_lines() const { return logged_; }

 private:
  TimeNs interval_ = 1'000'000'000;
  TimeNs last_log_ = 0;
  bool has_logged_ = false;
  std::uint64_t rejected_ = 0;
  std::uint64_t logged_ = 0;
};

}  // namespace rsoi::estimation
