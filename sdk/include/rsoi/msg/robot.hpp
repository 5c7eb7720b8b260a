#pragma once
#include <string>
#include <vector>

#include "rsoi/msg/header.hpp"

namespace rsoi::msg {

/// Joint positions (rad or m), velocities and efforts (N m or N), by joint name.
struct JointState {
  RSOI_MESSAGE_TYPE("rsoi.msg.JointState", 1);
  Header header;
  std::vector<std::string> name;
  std::vector<double> position;
  std::vector<double> velocity;
  std::vector<double> effort;
  RSOI_FIELDS(JointState, header, name, position, velocity, effort);
};

/// CRTK operating_state.
struct OperatingState {
  RSOI_MESSAGE_TYPE("rsoi.msg.OperatingState", 1);
  enum class State : std::uint8_t { kDisabled, kEnabled, kPaused, kFault };
  Header header;
  State state = State::kDisabled;
  bool is_homed = false;
  bool is_busy = false;
  RSOI_FIELDS(OperatingState, header, state, is_homed, is_busy);
};

/// CRTK state_command.
struct StateCommand {
  RSOI_MESSAGE_TYPE("rsoi.msg.StateCommand", 1);
  enum class Command : std::uint8_t { kEnable, kDisable, kPause, kResume };
  Header header;
  Command command = Command::kDisable;
  RSOI_FIELDS(StateCommand, header, command);
};

/// CRTK's names; an unknown state (from a newer peer) reads as FAULT, the state that commands
/// nothing.
constexpr EnumNames<4> RsoiDescribeEnum(OperatingState::State) {
  return {{"DISABLED", "ENABLED", "PAUSED", "FAULT"}, static_cast<std::uint8_t>(OperatingState::State::kFault)};
}
/// CRTK's names; an unknown command reads as disable, the one that stops motion.
constexpr EnumNames<4> RsoiDescribeEnum(StateCommand::Command) {
  return {{"enable", "disable", "pause", "resume"}, static_cast<std::uint8_t>(StateCommand::Command::kDisable)};
}

/// A dense array of doubles with its shape, row-major (the last index varies fastest): a 6 x N
/// jacobian is shape {6, N} and data[i * N + j] = J(i, j). CRTK's `jacobian` (ROS 2
/// std_msgs/Float64MultiArray on the dVRK).
struct Float64Array {
  RSOI_MESSAGE_TYPE("rsoi.msg.Float64Array", 1);
  Header header;
  std::vector<std::uint32_t> shape;  ///< size of each dimension; the product is data.size()
  std::vector<double> data;          ///< row-major
  RSOI_FIELDS(Float64Array, header, shape, data);
};

constexpr std::string_view ToString(OperatingState::State s) {
  const auto i = static_cast<std::size_t>(s);
  return i < 4 ? RsoiDescribeEnum(s).names[i] : "?";
}

constexpr std::string_view ToString(StateCommand::Command c) {
  const auto i = static_cast<std::size_t>(c);
  return i < 4 ? RsoiDescribeEnum(c).names[i] : "?";
}

}  // namespace rsoi::msg
