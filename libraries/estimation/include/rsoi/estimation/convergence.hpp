#pragma once
/// @file
/// "Converged" as the estimators report it: the norm of the parameter increment, relative to the
/// norm of the parameters, stayed below a threshold for a whole window of consecutive updates.

#include <cstdint>

namespace rsoi::estimation {

class ConvergenceMonitor {
 public:
  /// `threshold` > 0 (relative increment per update); `window` >= 1 updates.
  void Configure(double threshold, std::uint64_t window) {
    threshold_ = threshold;
    window_ = window < 1 ? 1 : window;
    Reset();
  }
  void Reset() { quiet_ = 0; }
  /// `relative_increment` = |theta_n - theta_{n-1}| / max(|theta_n|, tiny). Returns converged().
  bool Update(double relative_increment) {
    if (relative_increment < threshold_) {
      if (quiet_ < window_) ++quiet_;
    } else {
      quiet_ = 0;
    }
    return converged();
  }
  bool converged() const { return quiet_ >= window_; }
  double threshold() const { return threshold_; }
  std::uint64_t window() const { return window_; }

 private:
  double threshold_ = 1e-3;
  std::uint64_t window_ = 50;
  std::uint64_t quiet_ = 0;
};

}  // namespace rsoi::estimation
