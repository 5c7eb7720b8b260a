#pragma once
/// @file
/// The intra-process transport: one channel per connection, `latest` (one slot) or `queue`
/// (bounded ring, oldest dropped when full), optionally with a unit delay. Values are copied
/// through the writer's TypeOps into slots allocated once at wiring, so a hop never allocates
/// for fixed-size messages and never copies the pixels or points of shared-buffer messages.

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "manifest/manifest.hpp"
#include "rsoi/ports.hpp"

namespace rsoi::framework {

struct ChannelStats {
  std::uint64_t written = 0;       ///< samples pushed by the writer
  std::uint64_t read = 0;          ///< samples taken by the reader
  std::uint64_t dropped = 0;       ///< queue: oldest samples pushed out of a full queue
  std::uint64_t overwritten = 0;   ///< latest: samples replaced before they were read
  std::uint64_t stale_events = 0;  ///< times the reader saw its input go stale
};

/// A tiny test-and-test-and-set lock: uncontended in `sim`, briefly contended across rate-group
/// threads under `real`. It yields after a short spin, so a SCHED_FIFO waiter cannot starve a
/// preempted holder of the same priority on its core.
class SpinLock {
 public:
  void lock() noexcept {
    while (flag_.exchange(true, std::memory_order_acquire)) {
      for (int spins = 0; flag_.load(std::memory_order_relaxed); ++spins) {
        if (spins > 64) std::this_thread::yield();
      }
    }
  }
  void unlock() noexcept { flag_.store(false, std::memory_order_release); }

 private:
  std::atomic<bool> flag_{false};
};

class IntraChannel final : public rsoi::detail::ChannelWriter, public rsoi::detail::ChannelReader {
 public:
  IntraChannel(const TypeOps& type, Policy policy, std::size_t depth, bool delayed);
  ~IntraChannel() override;
  IntraChannel(const IntraChannel&) = delete;
  IntraChannel& operator=(const IntraChannel&) = delete;

  void Push(const void* value, TimeNs now) override;
  bool Pop(void* dst, rsoi::detail::SampleInfo* info) override;
  const TypeOps& type() const override { return type_; }
  void NoteStale() override { stale_events_.fetch_add(1, std::memory_order_relaxed); }

  /// Delayed channels: makes the samples written during the tick that just ended visible.
  void Commit();
  bool delayed() const { return delayed_; }
  /// True when a Pop would return a sample (for on_input triggers).
  bool HasUnread();
  ChannelStats stats() const;

 private:
  struct Ring {
    std::vector<void*> slots;
    std::vector<rsoi::detail::SampleInfo> info;
    std::size_t head = 0;  // oldest
    std::size_t count = 0;
  };
  /// Index of a free slot at the tail, dropping the oldest sample when the ring is full.
  std::size_t Reserve(Ring& ring);
  void PushInto(Ring& ring, const void* value, const rsoi::detail::SampleInfo& info);

  const TypeOps& type_;
  const Policy policy_;
  const bool delayed_;
  mutable SpinLock lock_;
  Ring visible_;
  Ring staged_;  // delayed channels only
  std::uint64_t seq_ = 0;
  ChannelStats stats_;
  std::atomic<std::uint64_t> stale_events_{0};
};

}  // namespace rsoi::framework
