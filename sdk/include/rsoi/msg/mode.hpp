#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "rsoi/msg/header.hpp"

namespace rsoi::msg {

/// Request a deployment mode change (DESIGN §7). Send it to the runtime's `mode_command` input.
struct ModeCommand {
  RSOI_MESSAGE_TYPE("rsoi.msg.ModeCommand", 1);
  Header header;
  std::string mode;
  std::uint64_t request_id = 0;
  RSOI_FIELDS(ModeCommand, header, mode, request_id);
};

/// The runtime's answer to a mode change, sent once every entering instance is active.
struct ModeAck {
  RSOI_MESSAGE_TYPE("rsoi.msg.ModeAck", 1);
  Header header;
  std::uint64_t request_id = 0;
  std::string mode;
  std::string previous_mode;
  bool success = false;
  std::string message;
  std::vector<std::string> activated;
  std::vector<std::string> deactivated;
  RSOI_FIELDS(ModeAck, header, request_id, mode, previous_mode, success, message, activated, deactivated);
};

}  // namespace rsoi::msg
