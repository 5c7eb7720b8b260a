// The tick's hand-off to a publisher thread (transport/handoff.hpp), without a middleware: order,
// drops when full, what a drained slot keeps, and the last drain at tear-down.
#include "transport/handoff.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "malloc_probe.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi::framework {
namespace {

using testing::MallocProbe;

msg::Vector3 Numbered(std::uint64_t seq) {
  msg::Vector3 v;
  v.header.seq = seq;
  v.header.frame_id = "a frame id longer than the small-string buffer";
  return v;
}

/// A writer whose "middleware" records the sequence numbers, and can be held (blocking its
/// Drain, as a slow socket would) until Open().
class RecordingWriter final : public Drainable {
 public:
  explicit RecordingWriter(std::size_t slots) : ring(TypeOpsOf<msg::Vector3>(), slots) {}
  std::size_t Drain() override {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      draining_ = true;
      cv_.notify_all();
      cv_.wait(lock, [&] { return open_; });
    }
    std::size_t n = 0;
    TimeNs t = 0;
    while (const void* v = ring.Front(&t)) {
      std::lock_guard<std::mutex> guard(mutex_);
      seen_.push_back(static_cast<const msg::Vector3*>(v)->header.seq);
      ring.Release();
      ++n;
    }
    return n;
  }
  bool Idle() const override { return ring.Empty(); }
  bool Push(std::uint64_t seq) {
    const msg::Vector3 v = Numbered(seq);
    return ring.TryPush(&v, 0);
  }
  void Hold() {
    std::lock_guard<std::mutex> guard(mutex_);
    open_ = false;
  }
  void Open() {
    std::lock_guard<std::mutex> guard(mutex_);
    open_ = true;
    cv_.notify_all();
  }
  /// Waits (10 s hang guard) until the publisher thread is inside Drain.
  bool WaitDraining() {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, std::chrono::seconds(10), [&] { return draining_; });
  }
  std::vector<std::uint64_t> Seen(std::size_t n) {
    for (int i = 0; i < 1000; ++i) {
      {
        std::lock_guard<std::mutex> guard(mutex_);
        if (seen_.size() >= n) return seen_;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::lock_guard<std::mutex> guard(mutex_);
    return seen_;
  }

  SampleRing ring;

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool open_ = true;
  bool draining_ = false;
  std::vector<std::uint64_t> seen_;
};

TEST(Handoff, ARingKeepsItsValuesInOrderAndRefusesAndCountsWhenFull) {
  SampleRing ring(TypeOpsOf<msg::Vector3>(), 3);
  EXPECT_EQ(ring.capacity(), 4u) << "rounded up to a power of two";
  for (std::uint64_t i = 1; i <= 6; ++i) {
    const msg::Vector3 v = Numbered(i);
    EXPECT_EQ(ring.TryPush(&v, static_cast<TimeNs>(i)), i <= 4);
  }
  EXPECT_EQ(ring.drops(), 2u);
  TimeNs t = 0;
  for (std::uint64_t i = 1; i <= 4; ++i) {
    const auto* v = static_cast<const msg::Vector3*>(ring.Front(&t));
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(v->header.seq, i);
    EXPECT_EQ(t, static_cast<TimeNs>(i));
    ring.Release();
  }
  EXPECT_EQ(ring.Front(&t), nullptr);
  EXPECT_TRUE(ring.Empty());
}

TEST(Handoff, ADrainedSlotLetsGoOfSharedBuffersSoTheTickNeverFreesThem) {
  SampleRing ring(TypeOpsOf<msg::Image>(), 1);
  msg::Image image;
  image.data = std::make_shared<const std::vector<std::uint8_t>>(16, 0);
  ASSERT_TRUE(ring.TryPush(&image, 0));
  EXPECT_EQ(image.data.use_count(), 2);
  TimeNs t = 0;
  ASSERT_NE(ring.Front(&t), nullptr);
  ring.Release();
  EXPECT_EQ(image.data.use_count(), 1);
}

TEST(Handoff, PushingIntoAndDrainingAWarmRingNeitherAllocatesNorFrees) {
  if (!MallocProbe::Supported()) GTEST_SKIP() << "the sanitizer replaces malloc";
  {
    MallocProbe sees;  // the probe itself sees a heap string: the object and its buffer
    delete new std::string(100, 'x');
    ASSERT_EQ(sees.calls().allocations, 2u);
    ASSERT_EQ(sees.calls().frees, 2u);
  }
  SampleRing ring(TypeOpsOf<msg::Vector3>(), 8);
  const msg::Vector3 v = Numbered(1);
  TimeNs t = 0;
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(ring.TryPush(&v, 0));  // every slot's string grows once
  while (ring.Front(&t) != nullptr) ring.Release();
  MallocProbe probe;
  for (int round = 0; round < 10; ++round) {
    for (int i = 0; i < 8; ++i) ASSERT_TRUE(ring.TryPush(&v, 0));
    while (ring.Front(&t) != nullptr) ring.Release();
  }
  EXPECT_EQ(probe.calls().allocations, 0u);
  EXPECT_EQ(probe.calls().frees, 0u);
}

TEST(Handoff, ThePublisherThreadWritesWhatTheTickQueuedAndASlowWriterCostsDropsNotWaits) {
  RecordingWriter writer(4);
  PublisherThread thread("test-pub");
  thread.Add(&writer);
  writer.Hold();
  ASSERT_TRUE(writer.Push(1));
  thread.Wake();
  ASSERT_TRUE(writer.WaitDraining()) << "the wake reached the sleeping thread";
  // The thread is stuck in the middleware now: the tick fills the ring, then drops, never waits.
  int accepted = 0;
  for (std::uint64_t i = 2; i <= 10; ++i) {
    if (writer.Push(i)) ++accepted;
    thread.Wake();
  }
  EXPECT_EQ(accepted, 3) << "slot 1 is still queued: 3 free of 4";
  EXPECT_EQ(writer.ring.drops(), 6u);
  writer.Open();
  EXPECT_EQ(writer.Seen(4), (std::vector<std::uint64_t>{1, 2, 3, 4}));
  // After a sleep, a new value wakes it again.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(writer.Push(11));
  thread.Wake();
  EXPECT_EQ(writer.Seen(5).back(), 11u);
  thread.Remove(&writer);
}

TEST(Handoff, RemovingAWriterWritesWhatItStillHolds) {
  RecordingWriter writer(8);
  PublisherThread thread("test-pub");
  thread.Add(&writer);
  writer.Hold();
  ASSERT_TRUE(writer.Push(1));
  thread.Wake();
  ASSERT_TRUE(writer.WaitDraining());
  ASSERT_TRUE(writer.Push(2));  // no wake: the tick's last value
  writer.Open();
  thread.Remove(&writer);
  EXPECT_EQ(writer.Seen(2), (std::vector<std::uint64_t>{1, 2}));
}

}  // namespace
}  // namespace rsoi::framework
