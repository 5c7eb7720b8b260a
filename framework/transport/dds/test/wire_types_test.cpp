// The converters alone: SDK value -> generated struct -> SDK value is exact for every standard
// message, including empty and large clouds and images.
#include "transport/dds/wire_types.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "OperatingState.h"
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

template <class T>
class WireRoundTrip : public ::testing::Test {};
TYPED_TEST_SUITE(WireRoundTrip, AllTypes, TypeNames);

TYPED_TEST(WireRoundTrip, ConvertsExactly) {
  const TypeParam value = Sample<TypeParam>();
  EXPECT_TRUE(Same(ThroughWire(value), value));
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
