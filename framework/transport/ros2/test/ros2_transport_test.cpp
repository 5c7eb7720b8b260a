// The ROS 2 endpoints within one process (two participants on a test domain): values survive the
// round trip through CDR and Cyclone, a multi-part type is reassembled, and bytes that do not
// decode are counted and dropped, never delivered.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include <dds/dds.h>
#include <gtest/gtest.h>

#include "malloc_probe.hpp"
#include "rsoi/msg/all.hpp"
#include "transport/ros2/raw_cdr.hpp"
#include "transport/ros2/ros2_transport.hpp"
#include "transport/ros2/topic_tools.hpp"

namespace rsoi::framework {
namespace {

int Domain(int k) { return 150 + (static_cast<int>(getpid()) * 3 + k) % 80; }

QosDecl Default() { return *Ros2QosProfile("default"); }

template <class T>
bool Receive(RemoteReader& r, T& out, double timeout_s = 5.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  rsoi::detail::SampleInfo info;
  while (std::chrono::steady_clock::now() < until) {
    if (r.Pop(&out, &info)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

void WaitMatched(RemoteWriter& w, RemoteReader& r) {
  for (int i = 0; i < 500 && (w.stats().matched == 0 || r.stats().matched == 0); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST(Ros2Transport, APoseArrivesAsWrittenWithItsRosTime) {
  const int domain = Domain(0);
  auto a = CreateRos2Transport(domain, false);
  auto b = CreateRos2Transport(domain, false);
  a->SetTimeOffset(1'700'000'000'000'000'000);  // the writer's epoch ...
  b->SetTimeOffset(1'700'000'000'000'000'000);  // ... and the reader's, as under the real clock
  auto w = a->CreateWriter("/test/pose", "rsoi.msg.Pose", 1, Default());
  auto r = b->CreateReader("/test/pose", "rsoi.msg.Pose", 1, Default());
  TimeNs now = 42;
  r->SetClock(&now);
  WaitMatched(*w, *r);
  msg::Pose p;
  p.header.stamp_ns = 123'456'789;
  p.header.frame_id = "PSM1_base";
  p.position = {0.1, -0.2, 0.3};
  p.orientation = Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5);
  w->Push(&p, 0);
  msg::Pose got;
  ASSERT_TRUE(Receive(*r, got));
  EXPECT_EQ(got.header.stamp_ns, p.header.stamp_ns) << "runtime time -> ROS time -> runtime time";
  EXPECT_EQ(got.header.frame_id, "PSM1_base");
  EXPECT_EQ(got.position, p.position);
  EXPECT_EQ(got.orientation.coeffs(), p.orientation.coeffs());
  for (int i = 0; i < 500 && w->stats().written == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(w->stats().written, 1u) << "by the publisher thread";
  EXPECT_EQ(w->stats().queue_drops, 0u);
  EXPECT_EQ(r->stats().read, 1u);
}

// What the 1 kHz tick does at a ROS 2 endpoint: Push copies into the hand-off ring (the publisher
// thread encodes and writes), Pop takes Cyclone's serialized sample and decodes it into a
// preallocated value. Neither allocates once warm; Pop frees the received sample (Cyclone's
// receive thread allocated it), which the test counts and reports.
TEST(Ros2Transport, TheTickPublishesWithoutTheHeapAndTakesWithoutAllocating) {
  if (!testing::MallocProbe::Supported()) GTEST_SKIP() << "the sanitizer replaces malloc";
  const int domain = Domain(4);
  auto a = CreateRos2Transport(domain, false);
  auto b = CreateRos2Transport(domain, false);
  auto w = a->CreateWriter("/test/alloc", "rsoi.msg.Pose", 1, Default());
  auto r = b->CreateReader("/test/alloc", "rsoi.msg.Pose", 1, Default());
  TimeNs now = 0;
  r->SetClock(&now);
  WaitMatched(*w, *r);
  msg::Pose p;
  p.header.frame_id = "a frame id longer than the small-string buffer";
  msg::Pose got;
  auto round = [&](std::uint64_t k, testing::HeapCalls* push, testing::HeapCalls* pop) {
    p.header.stamp_ns = static_cast<TimeNs>(k);
    {
      testing::MallocProbe probe;
      w->Push(&p, 0);
      if (push) *push = probe.calls();
    }
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    rsoi::detail::SampleInfo info;
    for (;;) {
      testing::MallocProbe probe;
      const bool popped = r->Pop(&got, &info);
      if (pop) {
        pop->allocations += probe.calls().allocations;
        pop->frees += probe.calls().frees;
      }
      if (popped && got.header.stamp_ns == static_cast<TimeNs>(k)) return true;
      if (std::chrono::steady_clock::now() > until) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  };
  for (std::uint64_t k = 1; k <= 2 * kHandoffSlots; ++k) ASSERT_TRUE(round(k, nullptr, nullptr));  // warm
  testing::HeapCalls push_total;
  testing::HeapCalls pop_total;
  constexpr int kRounds = 100;
  for (int k = 0; k < kRounds; ++k) {
    testing::HeapCalls push;
    ASSERT_TRUE(round(1000 + static_cast<std::uint64_t>(k), &push, &pop_total));
    push_total.allocations += push.allocations;
    push_total.frees += push.frees;
  }
  EXPECT_EQ(push_total.allocations, 0u);
  EXPECT_EQ(push_total.frees, 0u);
  EXPECT_EQ(pop_total.allocations, 0u);
  RecordProperty("frees_per_take", std::to_string(static_cast<double>(pop_total.frees) / kRounds));
  std::printf("ROS 2 Pop: %.2f frees per sample taken (the serdata Cyclone's receive thread allocated)\n",
              static_cast<double>(pop_total.frees) / kRounds);
}

TEST(Ros2Transport, AStereoPairTravelsAsLeftAndRightImagesAndIsReassembled) {
  const int domain = Domain(1);
  auto a = CreateRos2Transport(domain, false);
  auto b = CreateRos2Transport(domain, false);
  auto w = a->CreateWriter("/camera/stereo", "rsoi.msg.StereoImage", 1, Default());
  auto r = b->CreateReader("/camera/stereo", "rsoi.msg.StereoImage", 1, Default());
  TimeNs now = 0;
  r->SetClock(&now);
  WaitMatched(*w, *r);
  msg::StereoImage s;
  std::uint8_t first = 1;
  for (auto* img : {&s.left, &s.right}) {
    img->width = 4;
    img->height = 2;
    img->encoding = "mono8";
    img->stride = 4;
    std::vector<std::uint8_t> px(8);
    for (auto& v : px) v = first++;
    img->data = std::make_shared<const std::vector<std::uint8_t>>(std::move(px));
  }
  w->Push(&s, 0);
  msg::StereoImage got;
  ASSERT_TRUE(Receive(*r, got));
  ASSERT_TRUE(got.left.data && got.right.data);
  EXPECT_EQ(*got.left.data, *s.left.data);
  EXPECT_EQ(*got.right.data, *s.right.data);
  EXPECT_EQ(got.right.encoding, "mono8");
}

TEST(Ros2Transport, BytesThatDoNotDecodeAreCountedAndNeverDelivered) {
  const int domain = Domain(2);
  auto b = CreateRos2Transport(domain, false);
  auto r = b->CreateReader("/test/wrench", "rsoi.msg.Wrench", 1, Default());
  TimeNs now = 0;
  r->SetClock(&now);
  // A hostile writer: the right topic and type name, bytes that claim a 1 GB frame_id.
  const dds_entity_t pp = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  ASSERT_GT(pp, 0);
  const dds_entity_t topic = ros2dds::CreateRawTopic(pp, "rt/test/wrench", "geometry_msgs::msg::dds_::WrenchStamped_");
  ASSERT_GT(topic, 0);
  const dds_entity_t w = dds_create_writer(pp, topic, nullptr, nullptr);
  ASSERT_GT(w, 0);
  for (int i = 0; i < 500 && r->stats().matched == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ros2dds::RawSample bad;
  bad.bytes = {0x00, 0x01, 0x00, 0x00, 1, 0, 0, 0, 2, 0, 0, 0, 0x00, 0xca, 0x9a, 0x3b, 'b', 'a', 's', 'e'};
  ASSERT_EQ(dds_write(w, &bad), DDS_RETCODE_OK);
  ros2dds::RawSample truncated;
  truncated.bytes = {0x00, 0x01, 0x00, 0x00, 1, 0};
  ASSERT_EQ(dds_write(w, &truncated), DDS_RETCODE_OK);
  msg::Wrench got;
  EXPECT_FALSE(Receive(*r, got, 1.0));
  EXPECT_EQ(r->stats().write_errors, 2u) << "both samples counted as undecodable";
  EXPECT_EQ(r->stats().read, 0u);
  dds_delete(pp);
}

TEST(Ros2Transport, TopicDiscoveryDemanglesRosNamesAndTypes) {
  EXPECT_EQ(DemangleRos2Topic("rt/PSM1/measured_cp"), "/PSM1/measured_cp");
  EXPECT_EQ(DemangleRos2Topic("slave/measured_cp"), "");
  EXPECT_EQ(DemangleType("geometry_msgs::msg::dds_::PoseStamped_"), "geometry_msgs/msg/PoseStamped");
  EXPECT_EQ(DemangleType("rsoi::dds::Pose"), "rsoi.msg.Pose/1");
  EXPECT_EQ(DemangleType("SomeVendor::Type"), "SomeVendor::Type");
  EXPECT_EQ(Ros2DdsTopic("/PSM1/servo_cp"), "rt/PSM1/servo_cp");
  EXPECT_EQ(Ros2DdsTopic("PSM1/servo_cp"), "rt/PSM1/servo_cp");
}

}  // namespace
}  // namespace rsoi::framework
