#pragma once
/// @file
/// A received sample's CDR checked against the reads Cyclone's deserialiser will make of it.
///
/// Debian's Cyclone DDS 0.10.2 checks a received sample (dds_stream_normalize) before it reads it
/// (dds_stream_read), but in XCDR2, where 8-byte values are aligned to 4, the check counts a
/// sequence or array of 8-byte elements as 4 bytes each and a single 8-byte value as 4 bytes: a
/// sample claiming n doubles in 4n bytes passes, and the read then copies 8n bytes, past the end
/// of the buffer (fixed upstream after 0.10.x, cyclonedds commit 9dd9e75 "Fix in cdrstream
/// check_align for XCDR2"; tests/fuzz/open/README.md has the history). Every RSOI topic type is
/// @appendable and so XCDR2 on the wire, and a reader accepts XCDR2 whatever its QoS says, so any
/// peer on the network could send such a sample. RSOI's readers therefore take the serialized
/// sample (dds_takecdr) and walk it with this check, which makes exactly the reads dds_stream_read
/// makes, each bounded by the bytes received, before letting Cyclone deserialise it.

#include <cstddef>
#include <cstdint>

namespace rsoi::framework::dds {

/// The primitive sequences of a checked sample as the walk met them: each one's byte offset in
/// the idlc-generated struct (where its dds_sequence_t lives), its element count and its element
/// size. A reader sizes its own buffers from them before Cyclone deserialises (dds_transport.cpp:
/// no copy between the generated struct and the SDK value). Filled up to kCapacity entries; a
/// sequence beyond them is not recorded (and is then read the ordinary way).
struct SequenceCounts {
  struct Entry {
    std::uint32_t offset;
    std::uint32_t count;
    std::uint32_t element_size;
  };
  static constexpr std::size_t kCapacity = 16;
  Entry entries[kCapacity];
  std::size_t size = 0;
  /// The entry of the sequence at `offset`, or nullptr.
  const Entry* Find(std::uint32_t offset) const {
    for (std::size_t i = 0; i < size; ++i) {
      if (entries[i].offset == offset) return &entries[i];
    }
    return nullptr;
  }
};

/// Null when dds_stream_read of a sample of the type whose ops are `ops` stays within the
/// `size` bytes at `data` (the CDR body after the 4-byte encapsulation header, already
/// normalised to this machine's byte order by Cyclone); otherwise why it would not, as a static
/// string. `xcdr_version`: 1 or 2. Supports the operations RSOI's IDL compiles to (primitives,
/// strings, primitive arrays and sequences, sequences of strings, nested structs, appendable
/// structs); any other operation is refused ("an operation this check does not know"), which a
/// unit test rules out for every wire type. Allocation-free, never throws. With `counts`, also
/// records where the sample's primitive sequences are and how many elements each carries (only
/// meaningful when the result is null).
const char* WireSampleProblem(const std::uint32_t* ops, const unsigned char* data, std::uint32_t size,
                              std::uint32_t xcdr_version, SequenceCounts* counts = nullptr) noexcept;

/// The same for a whole serialized sample as a reader holds it (ddsi_serdata_to_ser_ref: the
/// encapsulation header, which says XCDR1 or XCDR2, then the body).
const char* SerializedSampleProblem(const std::uint32_t* ops, const unsigned char* sample, std::uint32_t size,
                                    SequenceCounts* counts = nullptr) noexcept;

}  // namespace rsoi::framework::dds
