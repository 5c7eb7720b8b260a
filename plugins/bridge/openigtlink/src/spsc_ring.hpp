#pragma once
// A lock-free single-producer single-consumer ring of preallocated slots: the hand-off between
// the 1 kHz tick and the bridge's network thread. Neither side blocks, locks or allocates; a full
// ring refuses the write (the producer counts the drop).
#include <atomic>
#include <cstddef>
#include <new>
#include <vector>

namespace rsoi::igtl_bridge {

template <class T>
class SpscRing {
 public:
  /// Allocates `capacity` slots (rounded up to a power of two); call before either side runs.
  void Reset(std::size_t capacity) {
    std::size_t n = 1;
    while (n < capacity) n <<= 1;
    slots_.assign(n, T{});
    mask_ = n - 1;
    head_.store(0, std::memory_order_relaxed);
    tail_.store(0, std::memory_order_relaxed);
  }
  std::size_t capacity() const { return slots_.size(); }

  /// Producer: the slot to fill, or nullptr when full. Publish() makes it visible.
  T* Claim() {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= slots_.size()) return nullptr;
    return &slots_[head & mask_];
  }
  void Publish() { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  /// Consumer: the oldest published slot, or nullptr when empty. Release() frees it.
  T* Front() {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[tail & mask_];
  }
  void Release() { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

 private:
  std::vector<T> slots_;
  std::size_t mask_ = 0;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace rsoi::igtl_bridge
