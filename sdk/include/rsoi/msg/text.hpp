#pragma once
/// @file
/// Text renderings (CSV, JSON) of any described message type, for generic recorders, the web view
/// and `--json` echo. Type-erased: they work on values whose C++ type the caller cannot name, by
/// walking the type's field list (TypeOps::description, rsoi/fields.hpp).
///
/// CSV: the header first as `stamp_s,seq,frame_id`; then one column per scalar, named by its path
/// (`force.x`, `k[3]`, `left.width`). Quaternions are `.x .y .z .w`, the order of Eigen's storage
/// and of the DDS wire. A variable-length sequence is one quoted column of its scalars joined by
/// spaces (`"0.1 0.2 0.3"`). A shared payload (image pixels, cloud points) is summarised by the
/// length of each of its sequences (`data.size`, `data.xyz.size`).

#include <string>
#include <string_view>
#include <vector>

#include "rsoi/export.hpp"
#include "rsoi/type.hpp"

namespace rsoi::msg {

/// Column names for `type`, starting with the header's (stamp_s, seq, frame_id). False if the
/// type has no field list.
RSOI_EXPORT bool CsvColumns(const TypeOps& type, std::vector<std::string>& columns);

/// Appends one CSV row (no newline) for `value` of `type`; false if the type has no field list.
RSOI_EXPORT bool AppendCsvRow(const TypeOps& type, const void* value, std::string& row);

struct JsonOptions {
  /// Render shared payloads (pixels as base64, every point) instead of their sizes.
  bool payloads = false;
  /// Indentation as nlohmann::json::dump takes it: -1 is one line.
  int indent = -1;
};

/// Appends `value` as one JSON object in field order: structs are objects, Eigen vectors and
/// quaternions {"x", "y", "z"(, "w")}, std::array and sequences arrays, enums their names,
/// NaN and infinities null. False if the type has no field list.
RSOI_EXPORT bool AppendJson(const TypeOps& type, const void* value, std::string& out, const JsonOptions& options = {});

}  // namespace rsoi::msg
