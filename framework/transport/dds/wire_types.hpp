#pragma once
/// @file
/// The wire format of every standard message (idl/*.idl, compiled by idlc) and the converters
/// between the SDK types and the generated C structs. Private to framework/transport/dds: this
/// header includes Cyclone DDS.

#include <string_view>
#include <vector>

#include <dds/dds.h>

#include "rsoi/type.hpp"

namespace rsoi::framework::dds {

/// Per-writer scratch for the pointer arrays of string sequences (the strings themselves are
/// borrowed from the SDK value, never copied).
struct WriteScratch {
  std::vector<char*> strings[3];
};

/// One standard message type on the wire.
struct WireType {
  std::string_view name;  ///< "rsoi.msg.Wrench"
  int version = 1;
  const dds_topic_descriptor_t* descriptor = nullptr;
  const TypeOps* ops = nullptr;  ///< the runtime's own TypeOps of the SDK type
  /// Fills a generated struct from an SDK value. The struct borrows the value's buffers and
  /// strings: it is valid while the value is, and must never be freed with dds_sample_free.
  void (*to_wire)(const void* sdk, void* wire, WriteScratch& scratch) = nullptr;
  /// Copies a received struct into an SDK value (which owns fresh buffers afterwards).
  void (*from_wire)(const void* wire, void* sdk) = nullptr;
};

/// The wire type of a message type, or nullptr when it has none.
const WireType* FindWireType(std::string_view name, int version);
/// Every wire type (the 17 standard messages).
const std::vector<WireType>& WireTypes();

}  // namespace rsoi::framework::dds
