#pragma once
/// @file
/// The live view's tap on one output port (serve/live_view.hpp): a ChannelWriter on the port's
/// write path, so every write is offered to it on the writer's tick.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

#include "rsoi/ports.hpp"

namespace rsoi::framework {

/// The producer is the port's rate-group thread, the consumer the server thread; a bounded SPSC
/// ring of values made once. Unwatched, a write costs one relaxed load; watched, writes closer
/// than `min_period_ns` of runtime time to the last one taken are skipped (decimation), and a
/// full ring drops the write and counts it. Never blocks, never allocates (for fixed-size types;
/// shared payloads are shared, not copied).
class LiveTap final : public rsoi::detail::ChannelWriter {
 public:
  LiveTap(const TypeOps& type, std::size_t depth, TimeNs min_period_ns)
      : type_(type), min_period_ns_(min_period_ns), slots_(std::max<std::size_t>(depth, 2)), times_(slots_.size()) {
    for (auto& s : slots_) s = type_.create();
  }
  ~LiveTap() override {
    for (void* s : slots_) type_.destroy(s);
  }
  LiveTap(const LiveTap&) = delete;
  LiveTap& operator=(const LiveTap&) = delete;

  void Push(const void* value, TimeNs now) override {
    if (!wanted_.load(std::memory_order_relaxed)) return;
    if (min_period_ns_ > 0 && have_last_ && now - last_ns_ < min_period_ns_) return;  // decimated
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) >= slots_.size()) {
      dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return;
    }
    const std::size_t i = tail % slots_.size();
    type_.copy(slots_[i], value);
    times_[i] = now;
    last_ns_ = now;
    have_last_ = true;
    tail_.store(tail + 1, std::memory_order_release);
  }

  template <class F>
  bool Take(F&& f) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return false;
    const std::size_t i = head % slots_.size();
    f(slots_[i], times_[i]);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  void set_wanted(bool w) { wanted_.store(w, std::memory_order_relaxed); }
  bool wanted() const { return wanted_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  const TypeOps& type() const { return type_; }

 private:
  const TypeOps& type_;
  const TimeNs min_period_ns_;
  std::vector<void*> slots_;
  std::vector<TimeNs> times_;
  TimeNs last_ns_ = 0;  // the producer's
  bool have_last_ = false;
  std::atomic<bool> wanted_{false};
  alignas(64) std::atomic<std::uint64_t> head_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
  alignas(64) std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace rsoi::framework
