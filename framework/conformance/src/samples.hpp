#pragma once
// Inputs for the conformance rig: a deterministic, plausible sample of every standard message
// type, generated from its field list (rsoi/msg/inspect.hpp) plus what a field list cannot say.
#include <cstdint>
#include <string_view>

#include "rsoi/time.hpp"
#include "rsoi/type.hpp"

namespace rsoi::testing::detail {

/// The SDK's TypeOps for a standard type ("rsoi.msg.Wrench/1"), or nullptr.
const TypeOps* StandardType(std::string_view full_name);

/// Fills `value` (of a described `type`) with sample number k at time `now`; false otherwise.
bool FillSample(const TypeOps& type, void* value, std::uint64_t k, TimeNs now);

}  // namespace rsoi::testing::detail
