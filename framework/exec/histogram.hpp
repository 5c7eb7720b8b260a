#pragma once
/// @file
/// A fixed-size log-linear histogram of durations (ns): constant memory, no allocation when
/// recording, about 3 % relative precision — enough for p50/p99/max of step times and jitter.
/// One thread records; others may read it while it does (the live view): every cell is Relaxed.

#include <array>
#include <bit>
#include <cstdint>

#include "exec/relaxed.hpp"

namespace rsoi::framework {

class LatencyHistogram {
 public:
  void Record(std::int64_t ns) {
    const std::uint64_t v = ns < 0 ? 0 : static_cast<std::uint64_t>(ns);
    ++buckets_[Bucket(v)];
    ++count_;
    if (v > max_.get()) max_ = v;
    sum_ += v;
  }
  std::uint64_t count() const { return count_.get(); }
  std::uint64_t max() const { return max_.get(); }
  double mean() const {
    const std::uint64_t count = count_.get();
    return count ? static_cast<double>(sum_.get()) / static_cast<double>(count) : 0.0;
  }
  /// The value below which a fraction q (0..1) of the samples fall (bucket midpoint; exact max).
  std::uint64_t Quantile(double q) const {
    const std::uint64_t count = count_.get();
    const std::uint64_t max = max_.get();
    if (count == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < kBuckets; ++b) {
      seen += buckets_[b];
      if (seen >= rank) {
        const std::uint64_t lo = Lower(b);
        const std::uint64_t hi = Lower(b + 1);
        const std::uint64_t mid = lo + (hi - lo) / 2;
        return mid > max ? max : mid;
      }
    }
    return max;
  }

 private:
  static constexpr int kSubBits = 5;  // 32 sub-buckets per power of two
  static constexpr std::size_t kBuckets = (64 - kSubBits + 1) << kSubBits;
  static std::size_t Bucket(std::uint64_t v) {
    if (v < (1u << kSubBits)) return static_cast<std::size_t>(v);
    const int msb = 63 - std::countl_zero(v);
    const int shift = msb - kSubBits;
    const std::uint64_t sub = (v >> shift) & ((1u << kSubBits) - 1);
    return (static_cast<std::size_t>(shift + 1) << kSubBits) + static_cast<std::size_t>(sub);
  }
  static std::uint64_t Lower(std::size_t b) {
    if (b < (1u << kSubBits)) return b;
    const std::size_t shift = (b >> kSubBits) - 1;
    const std::uint64_t sub = b & ((1u << kSubBits) - 1);
    return ((std::uint64_t{1} << kSubBits) | sub) << shift;
  }
  std::array<Relaxed<std::uint64_t>, kBuckets> buckets_{};
  Relaxed<std::uint64_t> count_ = 0;
  Relaxed<std::uint64_t> max_ = 0;
  Relaxed<std::uint64_t> sum_ = 0;
};

}  // namespace rsoi::framework
