// The converters alone: SDK value -> generated struct -> SDK value is exact for every standard
// message, including empty and large clouds and images.
#include "transport/dds/wire_types.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include <dds/ddsi/ddsi_cdrstream.h>

#include "OperatingState.h"
#include "PointCloud.h"
#include "rsoi/msg/inspect.hpp"
#include "samples.hpp"

namespace rsoi::framework::dds {
namespace {

using namespace testing;  // NOLINT

template <class T>
T ThroughWire(const T& value) {
  const WireType* type = FindWireType(T::kTypeName, T::kTypeVersion);
  EXPECT_NE(type, nullptr) << T::kTypeName;
  std::vector<std::max_align_t> wire((type->descriptor->m_size + sizeof(std::max_align_t) - 1) /
                                     sizeof(std::max_align_t));
  WriteScratch scratch;
  type->ToWire(&value, wire.data(), scratch);
  T back;
  type->FromWire(wire.data(), &back);
  return back;
}

/// Cyclone's XCDR2 serialisation (the CDR body) of a generated struct.
std::vector<unsigned char> Serialised(const WireType& type, const void* wire) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 2);
  dds_stream_write(&os, static_cast<const char*>(wire), type.descriptor->m_ops);
  std::vector<unsigned char> out(os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  return out;
}

/// What a DDS reader does with received bytes: the check (which also counts the sequences),
/// the prepared read into `back` through a zeroed generated struct, Cyclone's deserialiser
/// between. `after_prepare` sees the generated struct once prepared.
template <class T, class F>
void ReceivePrepared(const WireType& type, const std::vector<unsigned char>& bytes, T* back, F after_prepare) {
  SequenceCounts counts;
  std::vector<std::uint64_t> in(bytes.size() / 8 + 1, 0);
  std::memcpy(in.data(), bytes.data(), bytes.size());
  ASSERT_EQ(WireSampleProblem(type.descriptor->m_ops, reinterpret_cast<const unsigned char*>(in.data()),
                              static_cast<std::uint32_t>(bytes.size()), 2, &counts),
            nullptr);
  std::vector<std::uint64_t> wire(type.descriptor->m_size / 8 + 1, 0);  // zeroed as a reader's is (no padding)
  type.PrepareRead(wire.data(), back, counts);
  after_prepare(wire.data(), counts);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(bytes.size()), in.data(), 2);
  dds_stream_read(&is, reinterpret_cast<char*>(wire.data()), type.descriptor->m_ops);
  dds_istream_fini(&is);
  type.FromPreparedWire(wire.data(), back);
  type.FinishRead(wire.data());
  for (std::size_t i = 0; i < counts.size; ++i) {  // nothing of the value's is left in the struct
    dds_sequence_t seq;
    std::memcpy(&seq, reinterpret_cast<const char*>(wire.data()) + counts.entries[i].offset, sizeof seq);
    EXPECT_TRUE(seq._release || seq._buffer == nullptr) << type.name << " sequence at " << counts.entries[i].offset;
  }
  dds_stream_free_sample(wire.data(), type.descriptor->m_ops);  // what Cyclone allocated itself
}

template <class T>
class WireRoundTrip : public ::testing::Test {};
TYPED_TEST_SUITE(WireRoundTrip, AllTypes, TypeNames);

TYPED_TEST(WireRoundTrip, ConvertsExactly) {
  const TypeParam value = Sample<TypeParam>();
  EXPECT_TRUE(Same(ThroughWire(value), value));
}

TYPED_TEST(WireRoundTrip, ReadsStraightIntoTheValueAsADdsReaderDoes) {
  const TypeParam value = Sample<TypeParam>();
  const WireType* type = FindWireType(TypeParam::kTypeName, TypeParam::kTypeVersion);
  ASSERT_NE(type, nullptr);
  std::vector<std::max_align_t> wire(type->descriptor->m_size / sizeof(std::max_align_t) + 1);
  WriteScratch scratch;
  type->ToWire(&value, wire.data(), scratch);
  TypeParam back;
  ReceivePrepared(*type, Serialised(*type, wire.data()), &back, [](void*, const SequenceCounts&) {});
  EXPECT_TRUE(Same(back, value));
}

TYPED_TEST(WireRoundTrip, ConvertsADefaultValue) {
  const TypeParam value{};
  EXPECT_TRUE(Same(ThroughWire(value), value));
}

TEST(WireTypes, CoverEveryStandardMessage) {
  std::vector<std::string> wire;
  for (const auto& t : WireTypes()) wire.push_back(FullTypeName(t.name, t.version));
  for (const auto& name : msg::StandardTypeNames()) {
    EXPECT_NE(std::find(wire.begin(), wire.end(), name), wire.end()) << name << " has no wire type";
  }
  EXPECT_EQ(wire.size(), msg::StandardTypeNames().size());
}

TEST(WireTypes, UnknownTypeHasNone) {
  EXPECT_EQ(FindWireType("rsoi.msg.Wrench", 2), nullptr);
  EXPECT_EQ(FindWireType("my.Private", 1), nullptr);
}

TEST(WireRoundTripLarge, EmptyCloud) {
  const msg::PointCloud empty = MakeCloud(0, true);
  const msg::PointCloud back = ThroughWire(empty);
  EXPECT_TRUE(Same(back, empty));
  ASSERT_NE(back.data, nullptr);  // a received cloud always has a (possibly empty) buffer
  EXPECT_EQ(back.size(), 0u);
}

TEST(WireRoundTripLarge, HundredThousandPointCloudWithEveryChannel) {
  const msg::PointCloud cloud = MakeCloud(100'000, true);
  EXPECT_TRUE(Same(ThroughWire(cloud), cloud));
}

TEST(WireRoundTripLarge, AReceivedCloudIsDeserialisedStraightIntoItsOwnArrays) {
  // The check finds the five arrays where the generated struct has them; prepared, the struct's
  // sequences are the fresh payload's own storage, so Cyclone's deserialiser is the only copy.
  const msg::PointCloud cloud = MakeCloud(100'000, true);
  const WireType* type = FindWireType("rsoi.msg.PointCloud", 1);
  ASSERT_NE(type, nullptr);
  rsoi_dds_PointCloud wire{};
  WriteScratch scratch;
  type->ToWire(&cloud, &wire, scratch);
  msg::PointCloud back;
  back.data = cloud.data;  // the reader's previous sample, still held elsewhere: never written into
  ReceivePrepared(*type, Serialised(*type, &wire), &back, [&](void* w, const SequenceCounts& counts) {
    const auto* p = static_cast<const rsoi_dds_PointCloud*>(w);
    ASSERT_EQ(counts.size, 5u);
    EXPECT_EQ(counts.Find(offsetof(rsoi_dds_PointCloud, xyz))->count, 300'000u);
    EXPECT_EQ(counts.Find(offsetof(rsoi_dds_PointCloud, rgb))->count, 300'000u);
    EXPECT_EQ(counts.Find(offsetof(rsoi_dds_PointCloud, col))->count, 100'000u);
    ASSERT_NE(back.data, cloud.data);  // fresh
    EXPECT_EQ(static_cast<const void*>(p->xyz._buffer), static_cast<const void*>(back.data->xyz.data()));
    EXPECT_EQ(static_cast<const void*>(p->normals._buffer), static_cast<const void*>(back.data->normals.data()));
    EXPECT_EQ(static_cast<const void*>(p->rgb._buffer), static_cast<const void*>(back.data->rgb.data()));
    EXPECT_EQ(static_cast<const void*>(p->row._buffer), static_cast<const void*>(back.data->row.data()));
    EXPECT_EQ(static_cast<const void*>(p->col._buffer), static_cast<const void*>(back.data->col.data()));
    EXPECT_FALSE(p->xyz._release);
  });
  EXPECT_TRUE(Same(back, cloud));
}

TEST(WireRoundTripLarge, APartialTrailingPointIsDroppedWhenReadStraightToo) {
  // A malformed peer's xyz of 7 floats (two points and a third of one): not a whole number of
  // points, so not prepared; read through Cyclone's own buffer and cut to two points.
  const msg::PointCloud cloud = MakeCloud(3, false);
  const WireType* type = FindWireType("rsoi.msg.PointCloud", 1);
  ASSERT_NE(type, nullptr);
  rsoi_dds_PointCloud wire{};
  WriteScratch scratch;
  type->ToWire(&cloud, &wire, scratch);
  wire.xyz._length = 7;
  msg::PointCloud back;
  ReceivePrepared(*type, Serialised(*type, &wire), &back, [](void* w, const SequenceCounts& counts) {
    EXPECT_EQ(counts.Find(offsetof(rsoi_dds_PointCloud, xyz))->count, 7u);
    EXPECT_EQ(static_cast<const rsoi_dds_PointCloud*>(w)->xyz._buffer, nullptr);  // left to Cyclone
  });
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back.data->xyz[1], cloud.data->xyz[1]);
}

TEST(WireRoundTripLarge, StereoPairOf1280x768) {
  const msg::StereoImage pair{Head(3), MakeImage(1280, 768, 1), MakeImage(1280, 768, 2)};
  const msg::StereoImage back = ThroughWire(pair);
  EXPECT_TRUE(Same(back, pair));
  EXPECT_EQ(back.left.data->size(), 1280u * 768u * 3u);
}

TEST(WireRoundTripLarge, ImageWithoutPixels) {
  msg::Image im = MakeImage(0, 0, 0);
  EXPECT_TRUE(Same(ThroughWire(im), im));
  im.data = nullptr;
  EXPECT_TRUE(ThroughWire(im).empty());
}

TEST(WireConversion, UnknownEnumeratorsReadAsTheSafeValue) {
  const WireType* type = FindWireType("rsoi.msg.OperatingState", 1);
  ASSERT_NE(type, nullptr);
  std::vector<std::max_align_t> wire(sizeof(rsoi_dds_OperatingState) / sizeof(std::max_align_t) + 1);
  WriteScratch scratch;
  msg::OperatingState s = Sample<msg::OperatingState>();
  type->ToWire(&s, wire.data(), scratch);
  reinterpret_cast<std::uint8_t*>(wire.data())[offsetof(rsoi_dds_OperatingState, state)] = 200;  // from a newer peer
  msg::OperatingState back;
  type->FromWire(wire.data(), &back);
  EXPECT_EQ(back.state, msg::OperatingState::State::kFault);
}

}  // namespace
}  // namespace rsoi::framework::dds
