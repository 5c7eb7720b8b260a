#pragma once
/// @file
/// A value with one writer and any number of readers on other threads: the writer's update is a
/// plain load and store (no locked instruction on x86, so a 1 kHz tick pays nothing for it) and a
/// reader sees a recent value without a data race. The live view reads instance counters this
/// way while the rate groups run.

#include <atomic>

namespace rsoi::framework {

template <class T>
class Relaxed {
 public:
  Relaxed() = default;
  Relaxed(T v) : v_(v) {}  // NOLINT(google-explicit-constructor): stands in for a plain T
  Relaxed(const Relaxed& o) : v_(o.get()) {}
  Relaxed& operator=(const Relaxed& o) {
    set(o.get());
    return *this;
  }
  Relaxed& operator=(T v) {
    set(v);
    return *this;
  }
  ~Relaxed() = default;

  T get() const { return v_.load(std::memory_order_relaxed); }
  void set(T v) { v_.store(v, std::memory_order_relaxed); }
  operator T() const { return get(); }  // NOLINT(google-explicit-constructor)

  // The writer's updates: not atomic read-modify-writes, so only one thread may make them.
  Relaxed& operator++() {
    set(get() + 1);
    return *this;
  }
  Relaxed& operator+=(T d) {
    set(get() + d);
    return *this;
  }

 private:
  std::atomic<T> v_{};
};

}  // namespace rsoi::framework
