#pragma once
#include <cstdint>
#include <string>
#include <string_view>

#include "rsoi/fields.hpp"
#include "rsoi/time.hpp"

/// Standard message types (DESIGN §8). SI units at every port: metres, newtons, seconds, radians.
namespace rsoi::msg {

/// Carried by every message: when it was produced (runtime clock), in which frame, and its
/// position in its stream.
struct Header {
  TimeNs stamp_ns = 0;
  std::string frame_id;
  std::uint64_t seq = 0;
  bool operator==(const Header&) const = default;
  RSOI_FIELDS(Header, stamp_ns, frame_id, seq);
};

}  // namespace rsoi::msg

/// Declares the registered name and version of a message struct.
#define RSOI_MESSAGE_TYPE(name_literal, version_int)          \
  static constexpr std::string_view kTypeName = name_literal; \
  static constexpr int kTypeVersion = version_int
