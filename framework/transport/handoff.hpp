#pragma once
/// @file
/// The hand-off between a rate group's tick and a transport's publisher thread (DESIGN §11: edges
/// never touch the tick). Each writer owns a SampleRing, a bounded single-producer
/// single-consumer ring of preallocated values: the tick copies its value into the next free slot
/// (no lock; no allocation once a slot has held a value of that size) or, when the ring is full,
/// drops it and counts the drop. One PublisherThread per transport drains every ring into the
/// middleware. It sleeps on a futex when there is nothing to write; a tick wakes it with one
/// FUTEX_WAKE, and only when it sleeps.

#include <linux/futex.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "rsoi/time.hpp"
#include "rsoi/type.hpp"

namespace rsoi::framework {

/// How a transport's writers reach the middleware.
enum class Handoff {
  kThread,  ///< the tick queues the value, the transport's publisher thread writes it (real clock)
  kInline,  ///< the tick writes (sim clock: deterministic, local readers served within the write)
};

/// Slots per writer: 64 ticks of a 1 kHz group before a starved publisher thread drops.
inline constexpr std::size_t kHandoffSlots = 64;
/// At most, for a writer of a deep queue connection (its depth, when more than kHandoffSlots).
inline constexpr std::size_t kMaxHandoffSlots = 1024;

/// A bounded SPSC ring of `capacity` values of one type, created up front.
class SampleRing {
 public:
  SampleRing(const TypeOps& ops, std::size_t capacity) : ops_(ops), blank_(ops.create()) {
    std::size_t n = 1;
    while (n < capacity) n <<= 1;
    slots_.resize(n);
    for (auto& s : slots_) s.value = ops_.create();
    mask_ = n - 1;
  }
  ~SampleRing() {
    for (auto& s : slots_) ops_.destroy(s.value);
    ops_.destroy(blank_);
  }
  SampleRing(const SampleRing&) = delete;
  SampleRing& operator=(const SampleRing&) = delete;

  std::size_t capacity() const { return slots_.size(); }
  std::uint64_t drops() const { return drops_.load(std::memory_order_relaxed); }

  /// Producer (the tick): copies `value` into the next free slot; false, counted, when full.
  bool TryPush(const void* value, TimeNs t) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= slots_.size()) {
      drops_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    Slot& s = slots_[head & mask_];
    ops_.copy(s.value, value);
    s.time = t;
    // seq_cst: ordered before the producer's look at the consumer's sleep flag (PublisherThread).
    head_.store(head + 1, std::memory_order_seq_cst);
    return true;
  }

  /// Consumer: the oldest queued value (and its time), or nullptr when empty.
  const void* Front(TimeNs* t) const {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_seq_cst)) return nullptr;
    const Slot& s = slots_[tail & mask_];
    *t = s.time;
    return s.value;
  }
  /// Consumer: frees the front slot. Its shared buffers (images, clouds) are released here, on
  /// the consumer's thread, so the tick never frees them; strings and vectors keep their capacity.
  void Release() {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    ops_.copy(slots_[tail & mask_].value, blank_);
    tail_.store(tail + 1, std::memory_order_release);
  }
  bool Empty() const { return tail_.load(std::memory_order_relaxed) == head_.load(std::memory_order_seq_cst); }

 private:
  struct Slot {
    void* value = nullptr;
    TimeNs time = 0;
  };
  const TypeOps& ops_;
  void* blank_;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  alignas(64) std::atomic<std::uint64_t> drops_{0};
};

/// What a publisher thread drains: one writer's ring.
class Drainable {
 public:
  virtual ~Drainable() = default;
  /// Writes everything queued to the middleware; returns how many values it wrote.
  virtual std::size_t Drain() = 0;
  /// True when nothing is queued.
  virtual bool Idle() const = 0;
};

/// Waits (polling each millisecond, at most `timeout_ns`) until the publisher thread has written
/// what `ring` held: a slot is released only after its sample is written. For the end of a run,
/// before the summary counts what was written; never on a tick.
inline void WaitDrained(const SampleRing& ring, TimeNs timeout_ns) {
  for (TimeNs waited = 0; !ring.Empty() && waited < timeout_ns; waited += 1'000'000) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

/// One thread that writes what the ticks queued, for every writer of one transport. It runs
/// from the first Add to Stop (or destruction), which drains every ring a last time.
class PublisherThread {
 public:
  explicit PublisherThread(std::string name) : name_(std::move(name)) {}
  ~PublisherThread() { Stop(); }
  PublisherThread(const PublisherThread&) = delete;
  PublisherThread& operator=(const PublisherThread&) = delete;

  /// Set-up: drains `d` from now on (starts the thread on the first call).
  void Add(Drainable* d) {
    std::lock_guard<std::mutex> guard(mutex_);
    queues_.push_back(d);
    if (!thread_.joinable()) thread_ = std::thread([this] { Run(); });
  }
  /// Tear-down: writes what `d` still holds (on the caller's thread) and forgets it.
  void Remove(Drainable* d) {
    std::lock_guard<std::mutex> guard(mutex_);
    d->Drain();
    queues_.erase(std::remove(queues_.begin(), queues_.end(), d), queues_.end());
  }
  /// Producer, after a TryPush: wakes the thread if it sleeps (one syscall), else nothing.
  void Wake() {
    if (sleeping_.load(std::memory_order_seq_cst) != 0 && sleeping_.exchange(0, std::memory_order_seq_cst) != 0) {
      Futex(FUTEX_WAKE_PRIVATE, 1);
    }
  }
  /// Drains every ring a last time and joins the thread.
  void Stop() {
    if (!thread_.joinable()) return;
    stop_.store(true, std::memory_order_seq_cst);
    sleeping_.store(0, std::memory_order_seq_cst);
    Futex(FUTEX_WAKE_PRIVATE, 1);
    thread_.join();
  }

 private:
  void Run() {
    pthread_setname_np(pthread_self(), name_.substr(0, 15).c_str());
    for (;;) {
      {
        std::lock_guard<std::mutex> guard(mutex_);
        std::size_t wrote = 0;
        for (Drainable* d : queues_) wrote += d->Drain();
        if (wrote > 0) continue;
        if (stop_.load(std::memory_order_seq_cst)) return;
        // Announce the sleep, then look again: a value queued before the announcement is seen
        // here, one queued after it finds the flag set and wakes us.
        sleeping_.store(1, std::memory_order_seq_cst);
        const bool idle = std::all_of(queues_.begin(), queues_.end(), [](const Drainable* q) { return q->Idle(); });
        if (!idle || stop_.load(std::memory_order_seq_cst)) {
          sleeping_.store(0, std::memory_order_relaxed);
          continue;
        }
      }
      Futex(FUTEX_WAIT_PRIVATE, 1);  // returns at once unless the flag is still 1
      sleeping_.store(0, std::memory_order_relaxed);
    }
  }

  void Futex(int op, std::uint32_t value) {
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&sleeping_), op, value, nullptr, nullptr, 0);
  }

  std::string name_;
  std::mutex mutex_;  ///< the list of rings; held by the thread while it drains
  std::vector<Drainable*> queues_;
  alignas(64) std::atomic<std::uint32_t> sleeping_{0};  ///< the futex word: 1 while the thread sleeps
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t), "the futex word is a plain uint32");

}  // namespace rsoi::framework
