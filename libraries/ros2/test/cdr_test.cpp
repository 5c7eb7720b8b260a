// CDR as ROS 2 writes it: the test vector of docs (interop §1, checked with
// @foxglove/rosmsg2-serialization's MessageWriter), and a reader that refuses hostile lengths.
#include "rsoi/ros2/cdr.hpp"

#include <gtest/gtest.h>

#include "rsoi/msg/geometry.hpp"
#include "rsoi/ros2/mapping.hpp"

namespace rsoi::ros2 {
namespace {

std::string Hex(const std::vector<std::uint8_t>& b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (auto c : b) s += {d[c >> 4], d[c & 15]};
  return s;
}

std::vector<std::uint8_t> Bytes(const std::string& hex) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
    out.push_back(static_cast<std::uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  return out;
}

TEST(Cdr, AWrenchStampedIsTheBytesRos2Writes) {
  msg::Wrench w;
  w.header.stamp_ns = 1'000'000'002;
  w.header.frame_id = "base";
  w.force = {1, 2, 3};
  w.torque = {4, 5, 6};
  std::vector<std::uint8_t> out;
  CdrWriter cdr(out);
  Encode(w, cdr);
  ASSERT_EQ(out.size(), 76u);
  EXPECT_EQ(Hex(out).substr(0, 72),
            "00010000"
            "01000000"
            "02000000"
            "05000000"
            "62617365"
            "00"
            "00000000000000"
            "000000000000f03f");
  msg::Wrench back;
  Decode(out, back);
  EXPECT_EQ(back.header.stamp_ns, w.header.stamp_ns);
  EXPECT_EQ(back.header.frame_id, "base");
  EXPECT_EQ(back.torque, w.torque);
}

TEST(Cdr, BigEndianIsReadToo) {
  // Vector3Stamped{stamp 1 s / 0 ns, frame "", vector (1, 0, 0)} in CDR_BE.
  const auto be = Bytes(
      "00000000"
      "00000001"
      "00000000"
      "00000001"
      "00"
      "000000"
      "3ff0000000000000"
      "0000000000000000"
      "0000000000000000");
  msg::Vector3 v;
  Decode(be, v);
  EXPECT_EQ(v.header.stamp_ns, 1'000'000'000);
  EXPECT_EQ(v.value, Eigen::Vector3d(1, 0, 0));
}

TEST(Cdr, HostileLengthsAreRefusedBeforeAnythingIsAllocated) {
  // A string claiming 4 GB.
  auto bytes = Bytes(
      "00010000"
      "01000000"
      "02000000"
      "ffffffff");
  msg::Wrench w;
  try {
    Decode(bytes, w);
    FAIL() << "accepted";
  } catch (const CdrError& e) {
    EXPECT_STREQ(e.what(),
                 "CDR: a sequence at offset 12 claims 4294967295 elements, more than the 0 remaining bytes can hold");
  }
  // Cut short inside the doubles.
  bytes = Bytes(
      "00010000"
      "01000000"
      "02000000"
      "01000000"
      "00"
      "000000"
      "0000");
  try {
    Decode(bytes, w);
    FAIL() << "accepted";
  } catch (const CdrError& e) {
    EXPECT_STREQ(e.what(), "CDR: a value of 8 bytes at offset 20 runs past the end (2 bytes remain)");
  }
  // A string without its NUL, and an encapsulation that is not CDR.
  EXPECT_THROW(Decode(Bytes("00010000"
                            "01000000"
                            "02000000"
                            "01000000"
                            "41"),
                      w),
               CdrError);
  try {
    Decode(Bytes("00070000"), w);
    FAIL() << "accepted";
  } catch (const CdrError& e) {
    EXPECT_STREQ(e.what(),
                 "CDR: encapsulation 0,7 is not plain CDR (expected 0,1 little-endian or 0,0 big-endian; XCDR2 is not "
                 "used by ROS 2)");
  }
  EXPECT_THROW(Decode(Bytes("0001"), w), CdrError);
}

TEST(Cdr, RosTimeFloorsNegativeTimes) {
  EXPECT_EQ(ToRosTime(-1).sec, -1);
  EXPECT_EQ(ToRosTime(-1).nanosec, 999'999'999u);
  EXPECT_EQ(FromRosTime(ToRosTime(-1)), -1);
  EXPECT_EQ(FromRosTime(ToRosTime(1'234'567'890'123)), 1'234'567'890'123);
}

}  // namespace
}  // namespace rsoi::ros2
