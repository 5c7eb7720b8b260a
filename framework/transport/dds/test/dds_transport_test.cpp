// Through Cyclone DDS inside one process (serialised and deserialised as across processes):
// every type arrives exact; large values cross; partitions and domains isolate; QoS maps.
#include "transport/dds/dds_transport.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "Vector3.h"
#include "malloc_probe.hpp"
#include "samples.hpp"
#include "transport/ros2/raw_cdr.hpp"

namespace rsoi::framework {
namespace {

using namespace dds::testing;  // NOLINT

std::string UniquePartition(const std::string& what) { return "test." + what + "." + std::to_string(getpid()); }

/// Polls until a sample arrives; gives up after `tries` x 10 ms (a hang guard, not a timing check).
template <class T>
bool Receive(RemoteReader& reader, T& value, int tries = 500) {
  rsoi::detail::SampleInfo info;
  for (int i = 0; i < tries; ++i) {
    if (reader.Pop(&value, &info)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

/// Writes until the reader has matched (discovery is asynchronous), then once more.
template <class T>
bool SendReceive(RemoteWriter& writer, RemoteReader& reader, const T& sent, T& got) {
  for (int i = 0; i < 500 && reader.stats().matched == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  writer.Push(&sent, 0);
  return Receive(reader, got);
}

/// Waits until the writer's publisher thread has written `n` samples (a hang guard, not a timing
/// check): the tick only queues them.
bool Written(const RemoteWriter& writer, std::uint64_t n) {
  for (int i = 0; i < 500 && writer.stats().written < n; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return writer.stats().written >= n;
}

QosDecl Reliable(std::size_t history = 1) {
  QosDecl q;
  q.history = history;
  return q;
}

template <class T>
class DdsRoundTrip : public ::testing::Test {};
TYPED_TEST_SUITE(DdsRoundTrip, AllTypes, TypeNames);

TYPED_TEST(DdsRoundTrip, ArrivesExact) {
  auto transport = CreateDdsTransport(0, UniquePartition("types"));
  const std::string type(TypeParam::kTypeName);
  ASSERT_TRUE(transport->Supports(type, 1));
  auto w = transport->CreateWriter("rsoi/test/value", type, 1, Reliable());
  auto r = transport->CreateReader("rsoi/test/value", type, 1, Reliable());
  TimeNs now = 77;
  r->SetClock(&now);
  const TypeParam sent = Sample<TypeParam>();
  TypeParam got;
  ASSERT_TRUE(SendReceive(*w, *r, sent, got));
  EXPECT_TRUE(Same(got, sent));
  EXPECT_TRUE(Written(*w, 1));
  EXPECT_EQ(w->stats().written, 1u);
  EXPECT_EQ(w->stats().queue_drops, 0u);
  EXPECT_EQ(w->stats().queue_slots, kHandoffSlots);
  EXPECT_EQ(r->stats().read, 1u);
}

TEST(DdsTransport, StampsArrivalsWithTheReadersClock) {
  auto transport = CreateDdsTransport(0, UniquePartition("clock"));
  auto w = transport->CreateWriter("t", "rsoi.msg.Wrench", 1, Reliable());
  auto r = transport->CreateReader("t", "rsoi.msg.Wrench", 1, Reliable());
  TimeNs now = 5'000'000;
  r->SetClock(&now);
  for (int i = 0; i < 500 && r->stats().matched == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const msg::Wrench sent = Sample<msg::Wrench>();
  w->Push(&sent, 0);
  for (int i = 0; i < 500 && !r->HasUnread(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  now = 6'000'000;  // the sample was fetched at 5 ms
  msg::Wrench got;
  rsoi::detail::SampleInfo info;
  ASSERT_TRUE(r->Pop(&got, &info));
  EXPECT_EQ(info.write_time, 5'000'000);
  EXPECT_EQ(info.seq, 1u);
  EXPECT_FALSE(r->Pop(&got, &info));
}

TEST(DdsTransport, LargeCloudAndStereoPairCross) {
  auto transport = CreateDdsTransport(0, UniquePartition("large"));
  auto wc = transport->CreateWriter("cloud", "rsoi.msg.PointCloud", 1, Reliable());
  auto rc = transport->CreateReader("cloud", "rsoi.msg.PointCloud", 1, Reliable());
  auto ws = transport->CreateWriter("stereo", "rsoi.msg.StereoImage", 1, Reliable());
  auto rs = transport->CreateReader("stereo", "rsoi.msg.StereoImage", 1, Reliable());
  TimeNs now = 0;
  rc->SetClock(&now);
  rs->SetClock(&now);
  const msg::PointCloud cloud = MakeCloud(100'000, true);
  msg::PointCloud got_cloud;
  ASSERT_TRUE(SendReceive(*wc, *rc, cloud, got_cloud));
  EXPECT_TRUE(Same(got_cloud, cloud));
  const msg::StereoImage pair{Head(3), MakeImage(1280, 768, 1), MakeImage(1280, 768, 2)};
  msg::StereoImage got_pair;
  ASSERT_TRUE(SendReceive(*ws, *rs, pair, got_pair));
  EXPECT_TRUE(Same(got_pair, pair));
}

TEST(DdsTransport, QueueKeepsEverySampleInOrder) {
  auto transport = CreateDdsTransport(0, UniquePartition("queue"));
  auto w = transport->CreateWriter("q", "rsoi.msg.Vector3", 1, Reliable(8));
  auto r = transport->CreateReader("q", "rsoi.msg.Vector3", 1, Reliable(8));
  TimeNs now = 0;
  r->SetClock(&now);
  for (int i = 0; i < 500 && r->stats().matched == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  for (int i = 1; i <= 5; ++i) {
    msg::Vector3 v;
    v.header.seq = static_cast<std::uint64_t>(i);
    w->Push(&v, 0);
  }
  for (int i = 1; i <= 5; ++i) {
    msg::Vector3 got;
    ASSERT_TRUE(Receive(*r, got));
    EXPECT_EQ(got.header.seq, static_cast<std::uint64_t>(i));
  }
}

TEST(DdsTransport, LatestKeepsOnlyTheNewest) {
  auto transport = CreateDdsTransport(0, UniquePartition("latest"));
  auto w = transport->CreateWriter("l", "rsoi.msg.Vector3", 1, Reliable());
  auto r = transport->CreateReader("l", "rsoi.msg.Vector3", 1, Reliable());
  TimeNs now = 0;
  r->SetClock(&now);
  for (int i = 0; i < 500 && r->stats().matched == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  msg::Vector3 v;
  for (int i = 1; i <= 5; ++i) {
    v.header.seq = static_cast<std::uint64_t>(i);
    w->Push(&v, 0);
  }
  // Local delivery is synchronous: once written, all five are in the reader's cache, which
  // keeps the newest.
  ASSERT_TRUE(Written(*w, 5));
  msg::Vector3 got;
  ASSERT_TRUE(Receive(*r, got));
  EXPECT_EQ(got.header.seq, 5u);
  rsoi::detail::SampleInfo info;
  EXPECT_FALSE(r->Pop(&got, &info));
  EXPECT_EQ(r->stats().lost, 0u);          // the first sample this reader took from the writer
  EXPECT_EQ(r->stats().before_first, 4u);  // the four the history replaced before it
}

// A reader that falls behind a queue connection loses what its keep-last history overwrote, and
// counts it from the gaps in the writer's sample numbers: every written sample is either read or
// counted lost. (Inline writes to a reader in the same process are delivered within the write.)
TEST(DdsTransport, OverwrittenSamplesAreCountedLost) {
  auto transport = CreateDdsTransport(0, UniquePartition("lost"), Handoff::kInline);
  auto w = transport->CreateWriter("q", "rsoi.msg.Vector3", 1, Reliable(4));
  auto r = transport->CreateReader("q", "rsoi.msg.Vector3", 1, Reliable(4));
  TimeNs now = 0;
  r->SetClock(&now);
  msg::Vector3 v;
  msg::Vector3 got;
  v.header.seq = 1;
  ASSERT_TRUE(SendReceive(*w, *r, v, got));  // the writer's first sample: where counting starts
  for (std::uint64_t i = 2; i <= 101; ++i) {
    v.header.seq = i;
    w->Push(&v, 0);
  }
  rsoi::detail::SampleInfo info;
  std::vector<std::uint64_t> seqs;
  while (r->Pop(&got, &info)) seqs.push_back(got.header.seq);
  EXPECT_EQ(seqs, (std::vector<std::uint64_t>{98, 99, 100, 101}));
  EXPECT_EQ(r->stats().read, 5u);
  EXPECT_EQ(r->stats().lost, 96u);
  EXPECT_EQ(r->stats().before_first, 0u);
  EXPECT_EQ(w->stats().written, 101u);
}

// WaitUnread blocks until a sample is there (what an arrival group waits in) and gives up at its
// timeout when none comes.
TEST(DdsTransport, WaitUnreadWakesOnArrival) {
  auto transport = CreateDdsTransport(0, UniquePartition("wait"));
  auto w = transport->CreateWriter("a", "rsoi.msg.Vector3", 1, Reliable(16));
  auto r = transport->CreateReader("a", "rsoi.msg.Vector3", 1, Reliable(16));
  TimeNs now = 0;
  r->SetClock(&now);
  for (int i = 0; i < 500 && r->stats().matched == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_FALSE(r->WaitUnread(1'000'000));
  msg::Vector3 v;
  v.header.seq = 7;
  std::thread writer([&] { w->Push(&v, 0); });
  EXPECT_TRUE(r->WaitUnread(5'000'000'000));  // a hang guard: the push arrives within it
  writer.join();
  msg::Vector3 got;
  rsoi::detail::SampleInfo info;
  ASSERT_TRUE(r->Pop(&got, &info));
  EXPECT_EQ(got.header.seq, 7u);
  EXPECT_EQ(r->stats().lost, 0u);
}

// What the 1 kHz tick does at an RSOI DDS connection: Push copies into the hand-off ring (the
// publisher thread converts and writes), Pop takes into a preallocated struct and converts it
// into a preallocated value. Neither allocates once warm; Pop's frees (the sample Cyclone's
// receive thread allocated, released inside dds_take) are counted and reported.
TEST(DdsTransport, TheTickWritesWithoutTheHeapAndTakesWithoutAllocating) {
  if (!testing::MallocProbe::Supported()) GTEST_SKIP() << "the sanitizer replaces malloc";
  auto a = CreateDdsTransport(0, UniquePartition("alloc"));
  auto b = CreateDdsTransport(0, UniquePartition("alloc"));
  auto w = a->CreateWriter("alloc", "rsoi.msg.Wrench", 1, Reliable());
  auto r = b->CreateReader("alloc", "rsoi.msg.Wrench", 1, Reliable());
  TimeNs now = 0;
  r->SetClock(&now);
  for (int i = 0; i < 500 && (r->stats().matched == 0 || w->stats().matched == 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  msg::Wrench sent = Sample<msg::Wrench>();
  sent.header.frame_id = "a frame id longer than the small-string buffer";
  msg::Wrench got;
  auto round = [&](std::uint64_t k, testing::HeapCalls* push, testing::HeapCalls* pop) {
    sent.header.seq = k;
    {
      testing::MallocProbe probe;
      w->Push(&sent, 0);
      if (push) *push = probe.calls();
    }
    rsoi::detail::SampleInfo info;
    for (int i = 0; i < 25'000; ++i) {
      testing::MallocProbe probe;
      const bool popped = r->Pop(&got, &info);
      if (pop) {
        pop->allocations += probe.calls().allocations;
        pop->frees += probe.calls().frees;
      }
      if (popped && got.header.seq == k) return true;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return false;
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
  std::printf("DDS Pop: %.2f frees per sample taken (the serdata Cyclone's receive thread allocated)\n",
              static_cast<double>(pop_total.frees) / kRounds);
}

TEST(DdsTransport, PartitionsAndDomainsIsolate) {
  auto a = CreateDdsTransport(0, UniquePartition("a"));
  auto b = CreateDdsTransport(0, UniquePartition("b"));
  auto c = CreateDdsTransport(1, UniquePartition("a"));
  auto w = a->CreateWriter("iso", "rsoi.msg.Wrench", 1, Reliable());
  auto same = a->CreateReader("iso", "rsoi.msg.Wrench", 1, Reliable());
  auto other_partition = b->CreateReader("iso", "rsoi.msg.Wrench", 1, Reliable());
  auto other_domain = c->CreateReader("iso", "rsoi.msg.Wrench", 1, Reliable());
  TimeNs now = 0;
  same->SetClock(&now);
  other_partition->SetClock(&now);
  other_domain->SetClock(&now);
  msg::Wrench sent = Sample<msg::Wrench>();
  msg::Wrench got;
  ASSERT_TRUE(SendReceive(*w, *same, sent, got));
  rsoi::detail::SampleInfo info;
  EXPECT_FALSE(other_partition->Pop(&got, &info));
  EXPECT_FALSE(other_domain->Pop(&got, &info));
  EXPECT_EQ(other_partition->stats().matched, 0u);
  EXPECT_EQ(other_domain->stats().matched, 0u);
}

TEST(DdsTransport, IncompatibleReliabilityDoesNotMatch) {
  // Validation refuses this; the transport shows why: DDS silently never delivers.
  auto transport = CreateDdsTransport(0, UniquePartition("rxo"));
  QosDecl offer;
  offer.writer.reliability = Reliability::kBestEffort;
  QosDecl request;
  request.reader.reliability = Reliability::kReliable;
  auto w = transport->CreateWriter("rxo", "rsoi.msg.Wrench", 1, offer);
  auto r = transport->CreateReader("rxo", "rsoi.msg.Wrench", 1, request);
  EXPECT_EQ(r->stats().matched, 0u);
  EXPECT_EQ(w->stats().matched, 0u);
}

TEST(DdsTransport, TypesWithoutWireFormatAreRefusedNamingTheTopic) {
  auto transport = CreateDdsTransport(0, UniquePartition("unknown"));
  EXPECT_FALSE(transport->Supports("my.Private", 1));
  try {
    (void)transport->CreateWriter("mine", "my.Private", 1, Reliable());
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "topic 'mine': type my.Private/1 has no DDS wire format (only the standard messages do)");
  }
}

TEST(DdsTransport, ModeBusDeliversRequestsAndReportsToEveryone) {
  auto a = CreateDdsTransport(0, UniquePartition("modes"));
  auto b = CreateDdsTransport(0, UniquePartition("modes"));
  auto bus_a = a->CreateModeBus();
  auto bus_b = b->CreateModeBus();
  msg::ModeCommand cmd = Sample<msg::ModeCommand>();
  cmd.header.frame_id = "console";
  msg::ModeCommand heard;
  bool got = false;
  // Transient-local requests: b hears a's request even if it matched only after the write.
  bus_a->Request(cmd);
  for (int i = 0; i < 500 && !got; ++i) {
    got = bus_b->TakeRequest(heard);
    if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(got);
  EXPECT_TRUE(Same(heard, cmd));
  ASSERT_TRUE(bus_a->TakeRequest(heard));  // its own, through local delivery
  EXPECT_EQ(heard.header.frame_id, "console");
}

TEST(DdsTransport, SamplesCycloneWouldMisreadAreDroppedCountedAndLoggedOnce) {
  // A participant that is not RSOI, writing raw bytes on an RSOI topic with its type name: a
  // StereoImage without its right image (valid XCDR2 that Debian's Cyclone 0.10.2 aborts the
  // process reading) and a JointState claiming 14 doubles in 56 bytes (read past the end), then a
  // well-formed Vector3 on another topic. The reader refuses the first two before Cyclone reads
  // them (wire_check.hpp), counts them, and the process lives to read the third.
  const std::string part = UniquePartition("misread");
  auto transport = CreateDdsTransport(0, part);
  auto stereo = transport->CreateReader("rsoi/test/misread_stereo", "rsoi.msg.StereoImage", 1, Reliable(8));
  auto joints = transport->CreateReader("rsoi/test/misread_joints", "rsoi.msg.JointState", 1, Reliable(8));
  auto fine = transport->CreateReader("rsoi/test/misread_fine", "rsoi.msg.Vector3", 1, Reliable(8));

  const dds_entity_t pp = dds_create_participant(0, nullptr, nullptr);
  ASSERT_GT(pp, 0);
  dds_qos_t* q = dds_create_qos();
  dds_qset_partition1(q, part.c_str());
  const dds_entity_t pub = dds_create_publisher(pp, q, nullptr);
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 8);
  const dds_data_representation_id_t xcdr2 = DDS_DATA_REPRESENTATION_XCDR2;
  dds_qset_data_representation(q, 1, &xcdr2);
  struct Raw {
    dds_entity_t writer;
    ddsi_sertype* type;
  };
  auto raw = [&](const char* topic, const char* dds_type) {
    ddsi_sertype* st = ros2dds::CreateRawSertype(dds_type, /*xcdr2=*/true);
    const dds_entity_t t = dds_create_topic_sertype(pp, topic, &st, nullptr, nullptr, nullptr);
    EXPECT_GT(t, 0) << topic;
    return Raw{dds_create_writer(pub, t, q, nullptr), st};
  };
  const Raw w_stereo = raw("rsoi/test/misread_stereo", "rsoi::dds::StereoImage");
  const Raw w_joints = raw("rsoi/test/misread_joints", "rsoi::dds::JointState");
  const Raw w_fine = raw("rsoi/test/misread_fine", "rsoi::dds::Vector3");
  dds_delete_qos(q);
  for (int i = 0;
       i < 500 && (stereo->stats().matched == 0 || joints->stats().matched == 0 || fine->stats().matched == 0); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(stereo->stats().matched, 1u);
  ASSERT_EQ(joints->stats().matched, 1u);
  ASSERT_EQ(fine->stats().matched, 1u);

  auto write = [](const Raw& w, std::vector<std::uint8_t> body, std::uint8_t encoding = 0x09) {
    body.insert(body.begin(), {0x00, encoding, 0x00, 0x00});  // 0x09 D_CDR2_LE: XCDR2, appendable
    ASSERT_GE(dds_writecdr(w.writer, ros2dds::MakeSerdata(w.type, body.data(), body.size())), 0);
  };
  // The pair: its DHEADER (36) ends after the header and a left image whose own DHEADER is 0.
  const std::vector<std::uint8_t> pair = {36, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,              // DHEADER, header.stamp_ns
                                          1,  0, 0, 0, 0, 0, 0, 0,                          // header.frame_id "" (+pad)
                                          0,  0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,  // seq, writer_seq
                                          0,  0, 0, 0};                                     // left: DHEADER 0
  write(w_stereo, pair);
  std::vector<std::uint8_t> js = {0x84, 0,   0,  0, 0, 0,  0, 0, 0,  0, 0, 0, 1,   0,   0,   0,   0,   0,   0,
                                  0,    0,   0,  0, 0, 0,  0, 0, 0,  0, 0, 0, 0,   0,   0,   0,   0,  // seq, writer_seq
                                  0x24, 0,   0,  0, 2, 0,  0, 0, 10, 0, 0, 0, 'o', 'u', 't', 'e', 'r', '_', 'y',
                                  'a',  'w', 0,  0, 0, 12, 0, 0, 0,  0, 0, 0, 0,   1,   0,   0,   0,   0,   0,
                                  0,    0,   14, 0, 0, 0};
  js.resize(136, 0);
  write(w_joints, js);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 2);
  rsoi_dds_Vector3 v{};
  v.header.frame_id = const_cast<char*>("hostile_but_fine");
  v.value[0] = 0.5;
  dds_stream_write(&os, reinterpret_cast<const char*>(&v), rsoi_dds_Vector3_desc.m_ops);
  write(w_fine, std::vector<std::uint8_t>(os.m_buffer, os.m_buffer + os.m_index), 0x07);  // CDR2_LE: final
  dds_ostream_fini(&os);

  TimeNs now = 0;
  for (auto* r : {stereo.get(), joints.get(), fine.get()}) r->SetClock(&now);
  msg::Vector3 got;
  ASSERT_TRUE(Receive(*fine, got)) << "the process reads on";
  EXPECT_EQ(got.header.frame_id, "hostile_but_fine");
  EXPECT_EQ(got.value.x(), 0.5);
  msg::StereoImage pair_got;
  msg::JointState joints_got;
  rsoi::detail::SampleInfo info;
  for (int i = 0; i < 500 && (stereo->stats().write_errors == 0 || joints->stats().write_errors == 0); ++i) {
    EXPECT_FALSE(stereo->Pop(&pair_got, &info));
    EXPECT_FALSE(joints->Pop(&joints_got, &info));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(stereo->stats().write_errors, 1u) << "refused and counted";
  EXPECT_EQ(joints->stats().write_errors, 1u) << "refused and counted";
  EXPECT_EQ(stereo->stats().read, 0u);
  EXPECT_EQ(joints->stats().read, 0u);
  dds_delete(pp);
}

}  // namespace
}  // namespace rsoi::framework
