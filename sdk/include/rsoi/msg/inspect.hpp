#pragma once
/// @file
/// Generic operations on any described message value (rsoi/fields.hpp): finiteness with the
/// offending field named, field-wise equality, deterministic samples, and the registry of the
/// standard types. Type-erased, like rsoi/msg/text.hpp.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "rsoi/export.hpp"
#include "rsoi/time.hpp"
#include "rsoi/type.hpp"

namespace rsoi::msg {

/// The first NaN or infinite floating-point field of `value`, as
/// "TissueEstimate.parameters[2] is NaN" (or "is inf", "is -inf"); "" when every one is finite or
/// the type has no field list. Walks sequences, matrices and shared payloads too.
RSOI_EXPORT std::string FirstNonFinite(const TypeOps& type, const void* value);

/// False when any floating-point field of `value` is NaN or infinite (see FirstNonFinite).
RSOI_EXPORT bool AllFinite(const TypeOps& type, const void* value);

/// Field-wise equality of two values of `type`: numbers by ==, so a NaN is unequal to itself;
/// shared payloads by content (the same payload, or equal ones; none reads as an empty one). False for a
/// type without a field list.
RSOI_EXPORT bool Equal(const TypeOps& type, const void* a, const void* b);

/// Fills `value` with deterministic sample number k, produced at `now`: the header stamped
/// (now, seq k + 1, frame "world" unless set); floating-point fields small, positive and varying
/// with k; quaternions unit; integers small; booleans toggling every 100 samples; enums their
/// second enumerator; strings their field name; every sequence of one message the same length
/// (so parallel arrays agree); a shared payload filled once and kept. False for a type without a
/// field list. The conformance suite adds what a field list cannot say (pixel buffers that match
/// width x stride, unit normals) on top.
RSOI_EXPORT bool FillSample(const TypeOps& type, void* value, std::uint64_t k, TimeNs now);

/// Names of every standard message type ("rsoi.msg.Wrench/1", ...), in rsoi/msg/all.hpp's order.
RSOI_EXPORT std::vector<std::string> StandardTypeNames();

/// The SDK's TypeOps of a standard type ("rsoi.msg.Wrench/1"), or nullptr.
RSOI_EXPORT const TypeOps* StandardTypeOps(std::string_view full_name);

/// Every standard type's TypeOps, in rsoi/msg/all.hpp's order.
RSOI_EXPORT const std::vector<const TypeOps*>& StandardTypes();

/// Compile-time forms for code that knows the type.
template <Message T>
std::string FirstNonFinite(const T& value) {
  return FirstNonFinite(TypeOpsOf<T>(), &value);
}
template <Message T>
bool Equal(const T& a, const T& b) {
  return Equal(TypeOpsOf<T>(), &a, &b);
}

}  // namespace rsoi::msg
