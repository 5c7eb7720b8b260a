#pragma once
/// @file
/// The wire format of every standard message (idl/*.idl, compiled by idlc) and the one generic
/// converter between an SDK value and its idlc-generated C struct, driven by the message's field
/// list (rsoi/fields.hpp). Private to framework/transport/dds: this header includes Cyclone DDS.
///
/// The IDL of a type lists its fields in the field list's order, with these C forms:
/// scalars as themselves (bool as boolean, uint8 as octet, int32 as long, uint32 as unsigned long,
/// int64 as long long), enums as octet, std::string as string, fixed arrays (Eigen vectors,
/// quaternions x y z w, std::array) as T name[N], a std::vector of scalars or of fixed arrays of
/// scalars as one flat sequence<T>, std::vector<std::string> as sequence<string>, a described
/// struct as the nested IDL struct, and a shared payload as its contents in place (a payload
/// struct's members spliced into the message). Every Header on the wire ends in one member the
/// SDK's Header has not: `writer_seq`, the writing DDS writer's sample number. WireTypes() checks each type's computed
/// layout against idlc's (size and alignment) and refuses to start on a mismatch.

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include <dds/dds.h>

#include "rsoi/type.hpp"
#include "transport/dds/wire_check.hpp"

namespace rsoi::framework::dds {

/// Per-writer scratch for the pointer arrays of string sequences (the strings themselves are
/// borrowed from the SDK value, never copied). Reused: no allocation once warm.
struct WriteScratch {
  std::vector<std::vector<char*>> strings;
  std::size_t used = 0;
};

/// One step of a compiled conversion (wire_types.cpp): offsets into the SDK value and the wire
/// struct, measured once at start-up from the field list.
struct WireStep {
  enum Code : std::uint8_t { kCopy, kBool, kEnum, kString, kSequence, kStringSequence, kPayload };
  Code code = kCopy;
  std::uint32_t sdk = 0;   ///< byte offset in the SDK value (or payload)
  std::uint32_t wire = 0;  ///< byte offset in the wire struct
  std::uint32_t size = 0;  ///< kCopy: bytes
  const ValueDescription* desc = nullptr;
  std::vector<WireStep> steps;  ///< kPayload: the steps of the payload (SDK offsets in the payload)
};

/// One standard message type on the wire.
struct WireType {
  std::string_view name;  ///< "rsoi.msg.Wrench"
  int version = 1;
  const dds_topic_descriptor_t* descriptor = nullptr;
  const TypeOps* ops = nullptr;  ///< the SDK's TypeOps of the type (with its description)
  std::vector<WireStep> steps;   ///< the conversion, compiled from the field list
  /// Byte offset in the wire struct of the message's own header's writer_seq (a uint64), or
  /// kNoWriterSeq when the message has no top-level header.
  std::size_t writer_seq_at = kNoWriterSeq;
  static constexpr std::size_t kNoWriterSeq = static_cast<std::size_t>(-1);

  /// Fills a generated struct from an SDK value. The struct borrows the value's buffers and
  /// strings: it is valid while the value is, and must never be freed with dds_sample_free.
  void ToWire(const void* sdk, void* wire, WriteScratch& scratch) const;
  /// Copies a received struct into an SDK value (shared payloads are fresh afterwards).
  void FromWire(const void* wire, void* sdk) const;

  /// Reading a received sample without the copy between the generated struct and the SDK
  /// value, in three steps around Cyclone's deserialisation (ddsi_serdata_to_sample):
  /// PrepareRead makes `sdk`'s shared payloads fresh, sizes each of its flat sequences that
  /// `counts` (the wire check of the same sample) found to the count received, and points the
  /// generated struct's sequence at that storage (not Cyclone's to free), so that Cyclone's
  /// deserialiser writes the elements straight into the SDK value; FromPreparedWire then copies
  /// the rest (scalars, strings, and any sequence not prepared); FinishRead unhooks the borrowed
  /// storage from the generated struct. A sequence whose count is not a whole number of elements
  /// (a malformed peer) is not prepared: it is read into Cyclone's buffer and its trailing partial
  /// element dropped, as FromWire does.
  void PrepareRead(void* wire, void* sdk, const SequenceCounts& counts) const;
  void FromPreparedWire(const void* wire, void* sdk) const;
  void FinishRead(void* wire) const;
  /// Sets / reads the writer's sample number (no-ops / 0 without a top-level header).
  void SetWriterSeq(void* wire, std::uint64_t seq) const;
  std::uint64_t WriterSeq(const void* wire) const;
};

/// The wire type of a message type, or nullptr when it has none.
const WireType* FindWireType(std::string_view name, int version);
/// Every wire type (one per idl/*.idl but the nested-only Header).
const std::vector<WireType>& WireTypes();

/// The size and alignment of the C struct a description maps to (what idlc must have generated).
struct WireLayout {
  std::size_t size = 0;
  std::size_t align = 1;
};
/// Throws std::invalid_argument naming the field when a field has no wire form.
WireLayout LayoutOf(const ValueDescription& description);

}  // namespace rsoi::framework::dds
