#pragma once
/// @file
/// The runtime's own ports, as the pseudo-instance "runtime" of every manifest.

#include "rsoi/component.hpp"
#include "rsoi/msg/mode.hpp"

namespace rsoi::framework {

/// `runtime.mode_command` (in) and `runtime.mode_ack` (out); present in every process.
class RuntimePorts final : public Component {
 public:
  RuntimePorts()
      : mode_command(DeclareInput<msg::ModeCommand>("mode_command", {.units = "", .doc = "", .required = false})),
        mode_ack(DeclareOutput<msg::ModeAck>("mode_ack")) {}
  StepResult OnStep() override { return StepResult::kOk; }
  InputPort<msg::ModeCommand>& mode_command;
  OutputPort<msg::ModeAck>& mode_ack;
};

}  // namespace rsoi::framework
