// crtk_arm: a robot reached over its CRTK interface (a dVRK PSM over ROS 2 topics). The arm_*
// ports are the arm's topics (wired by the manifest's ros2 section); the others are those of a
// local robot, with a local robot's lifecycle.
#include <cstdio>

#include <rsoi/rsoi.hpp>

namespace {

using rsoi::msg::OperatingState;
using rsoi::msg::StateCommand;

class CrtkArm final : public rsoi::Component {
 public:
  CrtkArm()
      : servo_cp_(DeclareInput<rsoi::msg::Pose>(
            "servo_cp", {.units = "m",
                         .doc = "Position set-point from the graph (a controller's slave_servo_cp).",
                         .required = false})),
        state_command_(DeclareInput<StateCommand>(
            "state_command", {.units = "",
                              .doc = "enable / disable / pause / resume from the graph, forwarded to the arm.",
                              .required = false})),
        arm_cp_(DeclareInput<rsoi::msg::Pose>(
            "arm_measured_cp", {.units = "m", .doc = "The arm's measured_cp (ROS 2 /<arm>/measured_cp)."})),
        arm_cv_(DeclareInput<rsoi::msg::Twist>(
            "arm_measured_cv",
            {.units = "m/s", .doc = "The arm's measured_cv (/<arm>/measured_cv).", .required = false})),
        arm_cf_(DeclareInput<rsoi::msg::Wrench>(
            "arm_measured_cf", {.units = "N",
                                .doc = "The arm's measured force (the dVRK's /<arm>/body/measured_cf).",
                                .required = false})),
        arm_state_(DeclareInput<OperatingState>(
            "arm_operating_state",
            {.units = "", .doc = "The arm's operating_state (/<arm>/operating_state, latched).", .required = false})),
        measured_cp_(DeclareOutput<rsoi::msg::Pose>(
            "measured_cp", {.units = "m", .doc = "Measured tool position, while the arm's is fresh."})),
        measured_cv_(DeclareOutput<rsoi::msg::Twist>(
            "measured_cv", {.units = "m/s", .doc = "Measured tool velocity, while the arm's is fresh."})),
        measured_cf_(DeclareOutput<rsoi::msg::Wrench>(
            "measured_cf", {.units = "N", .doc = "Measured force, while the arm's is fresh."})),
        operating_state_(DeclareOutput<OperatingState>(
            "operating_state",
            {.units = "", .doc = "The arm's operating state; FAULT while its measurement is stale."})),
        arm_servo_cp_(DeclareOutput<rsoi::msg::Pose>(
            "arm_servo_cp",
            {.units = "m", .doc = "Set-point to the arm (/<arm>/servo_cp): servo_cp, or the held position."})),
        arm_command_(DeclareOutput<StateCommand>(
            "arm_state_command", {.units = "", .doc = "State commands to the arm (/<arm>/state_command)."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    frame_ = config.Get<std::string>("frame_id");
    enable_on_activate_ = config.Get<bool>("enable_on_activate");
    disable_on_stop_ = config.Get<bool>("disable_on_stop");
    require_homed_ = config.Get<bool>("require_homed");
    retry_ns_ = rsoi::FromSeconds(config.Get<double>("command_retry_s"));
    for (rsoi::msg::Header* h : {&pose_.header, &twist_.header, &wrench_.header, &state_.header}) h->frame_id = frame_;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    arm_ = OperatingState{};
    want_enabled_ = enable_on_activate_;
    last_enable_ns_ = kNever;
    holding_ = false;
    was_fresh_ = false;
    stale_episodes_ = 0;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    const rsoi::TimeNs now = Now();
    if (state_command_.Read() == rsoi::ReadStatus::kNew) {
      const StateCommand::Command c = state_command_.value().command;
      want_enabled_ = c == StateCommand::Command::kEnable || c == StateCommand::Command::kResume;
      Command(c);
    }
    if (arm_state_.Read() == rsoi::ReadStatus::kNew) arm_ = arm_state_.value();
    const bool enabled = arm_.state == OperatingState::State::kEnabled;
    // The arm may start after RSOI, or miss a command: ask again until it reports ENABLED.
    if (want_enabled_ && !enabled && (last_enable_ns_ == kNever || now - last_enable_ns_ >= retry_ns_)) {
      Command(StateCommand::Command::kEnable);
      last_enable_ns_ = now;
    }

    const bool fresh = rsoi::IsFresh(arm_cp_.Read());
    if (fresh) {
      const rsoi::msg::Pose& in = arm_cp_.value();
      pose_.header.stamp_ns = in.header.stamp_ns;
      pose_.position = in.position;
      pose_.orientation = in.orientation;
      Stamp(pose_.header);
      measured_cp_.Write(pose_);
      if (arm_cv_.connected() && rsoi::IsFresh(arm_cv_.Read())) {
        twist_.linear = arm_cv_.value().linear;
        twist_.angular = arm_cv_.value().angular;
        twist_.header.stamp_ns = arm_cv_.value().header.stamp_ns;
        Stamp(twist_.header);
        measured_cv_.Write(twist_);
      }
      if (arm_cf_.connected() && rsoi::IsFresh(arm_cf_.Read())) {
        wrench_.force = arm_cf_.value().force;
        wrench_.torque = arm_cf_.value().torque;
        wrench_.header.stamp_ns = arm_cf_.value().header.stamp_ns;
        Stamp(wrench_.header);
        measured_cf_.Write(wrench_);
      }
    } else if (was_fresh_) {
      // The arm's measurement went stale (the arm or the link is gone): its outputs stop, so the
      // graph's inputs from it go stale and a controller holds. Counted here, logged at
      // deactivation (logging allocates; the connection's stale count is in the run summary).
      ++stale_episodes_;
    }
    was_fresh_ = fresh;

    state_ = arm_;
    if (!fresh) state_.state = OperatingState::State::kFault;
    Stamp(state_.header);
    state_.header.stamp_ns = now;
    operating_state_.Write(state_);

    // Command only an enabled (homed) arm whose position is known.
    if (!fresh || !enabled || (require_homed_ && !arm_.is_homed)) {
      holding_ = false;
      return rsoi::StepResult::kOk;
    }
    const bool commanded = servo_cp_.connected() && rsoi::IsFresh(servo_cp_.Read());
    if (commanded) {
      setpoint_.position = servo_cp_.value().position;
      setpoint_.orientation = servo_cp_.value().orientation;
      holding_ = false;
    } else if (!holding_) {
      // No fresh set-point: hold where the arm is.
      setpoint_.position = pose_.position;
      setpoint_.orientation = pose_.orientation;
      holding_ = true;
    }
    setpoint_.header.stamp_ns = now;
    Stamp(setpoint_.header);
    arm_servo_cp_.Write(setpoint_);
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    if (stale_episodes_ > 0) {
      std::snprintf(line_, sizeof line_,
                    "the arm's measured_cp went stale %llu time(s) this activation: outputs withheld and no "
                    "set-points sent meanwhile",
                    static_cast<unsigned long long>(stale_episodes_));
      Log(rsoi::LogLevel::kWarn, line_);
    }
    Stop();
    return rsoi::CallbackReturn::kSuccess;
  }

  void OnSafeState() override { Stop(); }

 private:
  static constexpr rsoi::TimeNs kNever = -1;

  /// Hold at the last measured position, then disable.
  void Stop() {
    want_enabled_ = false;
    if (was_fresh_) {
      setpoint_.position = pose_.position;
      setpoint_.orientation = pose_.orientation;
      setpoint_.header.stamp_ns = Now();
      Stamp(setpoint_.header);
      arm_servo_cp_.Write(setpoint_);
    }
    if (disable_on_stop_) Command(StateCommand::Command::kDisable);
  }

  void Command(StateCommand::Command c) {
    command_.command = c;
    command_.header.stamp_ns = Now();
    Stamp(command_.header);
    arm_command_.Write(command_);
  }

  void Stamp(rsoi::msg::Header& h) {
    h.frame_id = frame_;
    h.seq = ++seq_;
  }

  rsoi::InputPort<rsoi::msg::Pose>& servo_cp_;
  rsoi::InputPort<StateCommand>& state_command_;
  rsoi::InputPort<rsoi::msg::Pose>& arm_cp_;
  rsoi::InputPort<rsoi::msg::Twist>& arm_cv_;
  rsoi::InputPort<rsoi::msg::Wrench>& arm_cf_;
  rsoi::InputPort<OperatingState>& arm_state_;
  rsoi::OutputPort<rsoi::msg::Pose>& measured_cp_;
  rsoi::OutputPort<rsoi::msg::Twist>& measured_cv_;
  rsoi::OutputPort<rsoi::msg::Wrench>& measured_cf_;
  rsoi::OutputPort<OperatingState>& operating_state_;
  rsoi::OutputPort<rsoi::msg::Pose>& arm_servo_cp_;
  rsoi::OutputPort<StateCommand>& arm_command_;
  std::string frame_;
  bool enable_on_activate_ = true;
  bool disable_on_stop_ = true;
  bool require_homed_ = true;
  rsoi::TimeNs retry_ns_ = 0;
  OperatingState arm_;
  bool want_enabled_ = false;
  rsoi::TimeNs last_enable_ns_ = kNever;
  bool holding_ = false;
  bool was_fresh_ = false;
  std::uint64_t stale_episodes_ = 0;
  std::uint64_t seq_ = 0;
  char line_[160] = {};
  rsoi::msg::Pose pose_;
  rsoi::msg::Twist twist_;
  rsoi::msg::Wrench wrench_;
  OperatingState state_;
  rsoi::msg::Pose setpoint_;
  StateCommand command_;
};

}  // namespace

RSOI_PLUGIN(CrtkArm, "crtk_arm", "1.0.0")
