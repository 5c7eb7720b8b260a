// The received-CDR check against Cyclone's own writer and reader: every wire type's samples as
// Cyclone serialises them pass, in XCDR1 and XCDR2; any sample the check passes is read by
// dds_stream_read within its bytes (the reader's final position says so, sanitizer or not); and
// the sample Debian's Cyclone 0.10.2 accepts and then reads 112 bytes past is refused.
#include "transport/dds/wire_check.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string_view>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "rsoi/msg/inspect.hpp"
#include "transport/dds/wire_types.hpp"

namespace rsoi::framework::dds {
namespace {

/// The encodings a type travels in: XCDR2 always; XCDR1 too for a final type (Cyclone refuses
/// XCDR1 for an appendable one, whose reader wants a delimited encoding).
std::vector<std::uint32_t> Encodings(const WireType& t) {
  if (t.descriptor->m_ops[0] == DDS_OP_DLC) return {2};
  return {1, 2};
}

/// Cyclone's serialisation (the CDR body, no encapsulation header) of a filled sample of `t`.
std::vector<unsigned char> Serialised(const WireType& t, std::uint32_t xcdr) {
  const std::unique_ptr<void, void (*)(void*) noexcept> value(t.ops->create(), t.ops->destroy);
  (void)msg::FillSample(*t.ops, value.get(), 3, 1'000'000'000);
  std::vector<std::uint64_t> wire((t.descriptor->m_size + 7) / 8, 0);
  WriteScratch scratch;
  t.ToWire(value.get(), wire.data(), scratch);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, xcdr);
  dds_stream_write(&os, reinterpret_cast<const char*>(wire.data()), t.descriptor->m_ops);
  std::vector<unsigned char> out(os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  return out;
}

/// What a reader does with received bytes: Cyclone's normaliser; if it accepts, the check; if
/// that passes, Cyclone's read, whose final position is returned in `read_to`.
enum class Verdict { kCycloneRefuses, kCheckRefuses, kRead };
Verdict Receive(const WireType& t, std::vector<unsigned char> bytes, std::uint32_t xcdr, std::uint32_t* read_to) {
  std::vector<std::uint64_t> buf(bytes.size() / 8 + 2, 0);  // aligned as a received sample is
  std::memcpy(buf.data(), bytes.data(), bytes.size());
  char* data = reinterpret_cast<char*>(buf.data());
  const auto size = static_cast<std::uint32_t>(bytes.size());
  std::uint32_t off = 0;
  if (dds_stream_normalize_data(data, &off, size, false, xcdr, t.descriptor->m_ops) == nullptr) {
    return Verdict::kCycloneRefuses;
  }
  if (WireSampleProblem(t.descriptor->m_ops, reinterpret_cast<const unsigned char*>(data), size, xcdr) != nullptr) {
    return Verdict::kCheckRefuses;
  }
  void* wire = std::calloc(1, t.descriptor->m_size);
  dds_istream_t is;
  dds_istream_init(&is, size, data, xcdr);
  dds_stream_read(&is, static_cast<char*>(wire), t.descriptor->m_ops);
  *read_to = is.m_index;
  dds_istream_fini(&is);
  dds_stream_free_sample(wire, t.descriptor->m_ops);
  std::free(wire);
  return Verdict::kRead;
}

void SetU32(std::vector<unsigned char>& b, std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, 4); }
std::uint32_t U32(const std::vector<unsigned char>& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

TEST(WireCheck, PassesWhatCycloneWritesForEveryTypeInBothEncodings) {
  for (const WireType& t : WireTypes()) {
    for (std::uint32_t xcdr : Encodings(t)) {
      const auto bytes = Serialised(t, xcdr);
      EXPECT_EQ(WireSampleProblem(t.descriptor->m_ops, bytes.data(), static_cast<std::uint32_t>(bytes.size()), xcdr),
                nullptr)
          << t.name << " XCDR" << xcdr;
      std::uint32_t read_to = 0;
      EXPECT_EQ(Receive(t, bytes, xcdr, &read_to), Verdict::kRead) << t.name << " XCDR" << xcdr;
      EXPECT_EQ(read_to, bytes.size()) << t.name << " XCDR" << xcdr << ": every byte is read";
    }
  }
}

TEST(WireCheck, NothingItPassesIsReadPastItsEnd) {
  // Every sample cut short by 1..n bytes, as is and (XCDR2) with its outer DHEADER lowered to
  // match: whatever Cyclone's normaliser and then the check let through, Cyclone reads within it.
  int cyclone_accepts = 0;
  int check_refuses = 0;
  for (const WireType& t : WireTypes()) {
    for (std::uint32_t xcdr : Encodings(t)) {
      const auto full = Serialised(t, xcdr);
      for (std::size_t cut = 1; cut < full.size(); ++cut) {
        for (bool lower_dheader : {false, true}) {
          if (lower_dheader && (xcdr != 2 || U32(full, 0) < cut)) continue;
          std::vector<unsigned char> bytes(full.begin(), full.end() - static_cast<std::ptrdiff_t>(cut));
          if (lower_dheader && bytes.size() >= 4) SetU32(bytes, 0, U32(full, 0) - static_cast<std::uint32_t>(cut));
          std::uint32_t read_to = 0;
          const Verdict v = Receive(t, bytes, xcdr, &read_to);
          if (v != Verdict::kCycloneRefuses) ++cyclone_accepts;
          if (v == Verdict::kCheckRefuses) ++check_refuses;
          if (v == Verdict::kRead) {
            EXPECT_LE(read_to, bytes.size()) << t.name << " XCDR" << xcdr << " cut by " << cut;
          }
        }
      }
    }
  }
  // With Debian's 0.10.2 the normaliser lets through samples cut inside a trailing double (it
  // counts 4 of its 8 bytes): the check is what refuses them. A fixed Cyclone refuses them itself.
  RecordProperty("cyclone_accepts", cyclone_accepts);
  RecordProperty("check_refuses", check_refuses);
  EXPECT_GT(cyclone_accepts, 0);
}

TEST(WireCheck, RefusesTheSampleCyclone0102ReadsPastTheEndOf) {
  // tests/fuzz/open/README.md: an XCDR2 JointState whose `position` claims 14 doubles (112
  // bytes) in the 56 bytes left. Debian's normaliser accepts it; its reader copies 112 bytes.
  const WireType* t = FindWireType("rsoi.msg.JointState", 1);
  ASSERT_NE(t, nullptr);
  std::vector<unsigned char> b = {
      0x84, 0, 0, 0,                                                        // DHEADER: 132 bytes follow
      0,    0, 0, 0, 0,   0,   0,   0,                                      // header.stamp_ns
      1,    0, 0, 0, 0,   0,   0,   0,                                      // header.frame_id "" (+pad)
      0,    0, 0, 0, 0,   0,   0,   0,                                      // header.seq
      0,    0, 0, 0, 0,   0,   0,   0,                                      // header.writer_seq
      0x24, 0, 0, 0, 2,   0,   0,   0,                                      // name: 36 bytes, 2 strings
      10,   0, 0, 0, 'o', 'u', 't', 'e', 'r', '_', 'y', 'a', 'w', 0, 0, 0,  // "outer_yaw" (+pad)
      12,   0, 0, 0, 0,   0,   0,   0,   1,   0,   0,   0,   0,   0, 0, 0,  // a 12-byte string
      14,   0, 0, 0};                                                       // position: 14 doubles...
  b.resize(136, 0);                                                         // ... in 56 bytes
  std::vector<std::uint64_t> buf(b.size() / 8 + 2, 0);
  std::memcpy(buf.data(), b.data(), b.size());
  char* data = reinterpret_cast<char*>(buf.data());
  std::uint32_t off = 0;
  const bool cyclone_accepts = dds_stream_normalize_data(data, &off, static_cast<std::uint32_t>(b.size()), false, 2,
                                                         t->descriptor->m_ops) != nullptr;
  RecordProperty("cyclone_accepts", cyclone_accepts ? 1 : 0);
  EXPECT_STREQ(WireSampleProblem(t->descriptor->m_ops, reinterpret_cast<const unsigned char*>(data),
                                 static_cast<std::uint32_t>(b.size()), 2),
               "its CDR claims more data than it carries (a length, a count or an 8-byte value runs past the end "
               "of the sample: the sender is broken or hostile)");
}

TEST(WireCheck, RefusesAStereoPairWithoutItsRightImage) {
  // A StereoImage whose DHEADER ends after `left`: valid XCDR2 (an appendable struct's trailing
  // members may be absent) that Cyclone's normaliser accepts, but Cyclone 0.10.2's reader aborts
  // the process filling in the absent appendable Image's default. Every cut the normaliser
  // accepts is refused (the others run past the end, 8-byte values counted as 4).
  const WireType* t = FindWireType("rsoi.msg.StereoImage", 1);
  ASSERT_NE(t, nullptr);
  const auto full = Serialised(*t, 2);
  int absent = 0;
  for (std::size_t cut = 1; cut < U32(full, 0); ++cut) {
    std::vector<unsigned char> bytes(full.begin(), full.end() - static_cast<std::ptrdiff_t>(cut));
    SetU32(bytes, 0, U32(full, 0) - static_cast<std::uint32_t>(cut));
    std::vector<std::uint64_t> buf(bytes.size() / 8 + 2, 0);
    std::memcpy(buf.data(), bytes.data(), bytes.size());
    std::uint32_t off = 0;
    const auto size = static_cast<std::uint32_t>(bytes.size());
    if (dds_stream_normalize_data(reinterpret_cast<char*>(buf.data()), &off, size, false, 2, t->descriptor->m_ops) ==
        nullptr) {
      continue;
    }
    const char* why =
        WireSampleProblem(t->descriptor->m_ops, reinterpret_cast<const unsigned char*>(buf.data()), size, 2);
    ASSERT_NE(why, nullptr) << "cut by " << cut;  // else Cyclone's read would abort() or run past the end
    if (std::string_view(why) ==
        "it leaves out a nested appendable struct (Cyclone DDS 0.10.2 aborts the process "
        "when it fills in the struct's default)") {
      ++absent;
    }
  }
  EXPECT_GE(absent, 1) << "the cut that ends the pair after its left image";
}

TEST(WireCheck, ReadsTheEncapsulationHeader) {
  const WireType* t = FindWireType("rsoi.msg.Vector3", 1);
  ASSERT_NE(t, nullptr);
  auto body = Serialised(*t, 2);
  std::vector<unsigned char> sample = {0x00, 0x09, 0x00, 0x00};  // D_CDR2_LE: XCDR2, appendable, little-endian
  sample.insert(sample.end(), body.begin(), body.end());
  EXPECT_EQ(SerializedSampleProblem(t->descriptor->m_ops, sample.data(), static_cast<std::uint32_t>(sample.size())),
            nullptr);
  sample.resize(sample.size() - 4);  // the last double cut in half
  SetU32(sample, 4, U32(sample, 4) - 4);
  EXPECT_NE(SerializedSampleProblem(t->descriptor->m_ops, sample.data(), static_cast<std::uint32_t>(sample.size())),
            nullptr);
  EXPECT_STREQ(SerializedSampleProblem(t->descriptor->m_ops, sample.data(), 3),
               "it is shorter than its encapsulation header");
  const unsigned char pl_cdr[4] = {0x00, 0x02, 0x00, 0x00};  // PL_CDR_BE: XCDR1 parameter lists
  EXPECT_STREQ(SerializedSampleProblem(t->descriptor->m_ops, pl_cdr, 4),
               "its encapsulation is neither XCDR1 nor XCDR2");
}

}  // namespace
}  // namespace rsoi::framework::dds
