// mock_robot: a CRTK-speaking stand-in for a real robot, for plugin authors' own tests.
#include <cmath>

#include <rsoi/rsoi.hpp>

namespace {

using rsoi::msg::OperatingState;
using rsoi::msg::StateCommand;

class MockRobot final : public rsoi::Component {
 public:
  MockRobot()
      : servo_cp_(DeclareInput<rsoi::msg::Pose>(
            "servo_cp", {.units = "m", .doc = "Position set-point (CRTK servo_cp).", .required = false})),
        servo_cf_(DeclareInput<rsoi::msg::Wrench>(
            "servo_cf", {.units = "N", .doc = "Force set-point (CRTK servo_cf).", .required = false})),
        state_command_(DeclareInput<StateCommand>(
            "state_command",
            {.units = "", .doc = "enable / disable / pause / resume (CRTK state_command).", .required = false})),
        measured_cp_(DeclareOutput<rsoi::msg::Pose>("measured_cp", {.units = "m", .doc = "Measured tool pose."})),
        measured_cv_(
            DeclareOutput<rsoi::msg::Twist>("measured_cv", {.units = "m/s", .doc = "Measured tool velocity."})),
        measured_cf_(DeclareOutput<rsoi::msg::Wrench>("measured_cf", {.units = "N", .doc = "Force being applied."})),
        operating_state_(
            DeclareOutput<OperatingState>("operating_state", {.units = "", .doc = "CRTK operating state."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    initial_ = config.Get<Eigen::Vector3d>("initial_position");
    tau_ = config.Get<double>("time_constant_s");
    start_enabled_ = config.Get<bool>("start_enabled");
    const std::string frame = config.Get<std::string>("frame_id");
    pose_.header.frame_id = twist_.header.frame_id = wrench_.header.frame_id = state_.header.frame_id = frame;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    pose_.position = initial_;
    twist_.linear.setZero();
    wrench_.force.setZero();
    state_.state = start_enabled_ ? OperatingState::State::kEnabled : OperatingState::State::kDisabled;
    state_.is_homed = true;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    if (state_command_.Read() == rsoi::ReadStatus::kNew) Apply(state_command_.value().command);
    const bool enabled = state_.state == OperatingState::State::kEnabled;
    const bool cp_fresh = rsoi::IsFresh(servo_cp_.Read());
    const bool cf_fresh = rsoi::IsFresh(servo_cf_.Read());
    // Only an enabled robot with a fresh set-point moves; otherwise it holds still.
    const Eigen::Vector3d before = pose_.position;
    if (enabled && cp_fresh) {
      const double alpha = 1.0 - std::exp(-dt() / tau_);
      pose_.position += alpha * (servo_cp_.value().position - pose_.position);
      pose_.orientation = servo_cp_.value().orientation;
    }
    twist_.linear = (pose_.position - before) / dt();
    wrench_.force = enabled && cf_fresh ? servo_cf_.value().force : Eigen::Vector3d::Zero();
    wrench_.torque = enabled && cf_fresh ? servo_cf_.value().torque : Eigen::Vector3d::Zero();
    Publish();
    return rsoi::StepResult::kOk;
  }

  void OnSafeState() override {
    twist_.linear.setZero();
    wrench_.force.setZero();
    wrench_.torque.setZero();
    state_.state = OperatingState::State::kFault;
    Publish();
  }

 private:
  void Apply(StateCommand::Command c) {
    using C = StateCommand::Command;
    if (state_.state == OperatingState::State::kFault) return;  // a fault is cleared by re-activation only
    if (c == C::kEnable || c == C::kResume) state_.state = OperatingState::State::kEnabled;
    if (c == C::kDisable) state_.state = OperatingState::State::kDisabled;
    if (c == C::kPause) state_.state = OperatingState::State::kPaused;
  }

  void Publish() {
    const rsoi::TimeNs now = Now();
    ++seq_;
    for (rsoi::msg::Header* h : {&pose_.header, &twist_.header, &wrench_.header, &state_.header}) {
      h->stamp_ns = now;
      h->seq = seq_;
    }
    measured_cp_.Write(pose_);
    measured_cv_.Write(twist_);
    measured_cf_.Write(wrench_);
    operating_state_.Write(state_);
  }

  rsoi::InputPort<rsoi::msg::Pose>& servo_cp_;
  rsoi::InputPort<rsoi::msg::Wrench>& servo_cf_;
  rsoi::InputPort<StateCommand>& state_command_;
  rsoi::OutputPort<rsoi::msg::Pose>& measured_cp_;
  rsoi::OutputPort<rsoi::msg::Twist>& measured_cv_;
  rsoi::OutputPort<rsoi::msg::Wrench>& measured_cf_;
  rsoi::OutputPort<OperatingState>& operating_state_;
  Eigen::Vector3d initial_ = Eigen::Vector3d::Zero();
  double tau_ = 0.02;
  bool start_enabled_ = true;
  std::uint64_t seq_ = 0;
  rsoi::msg::Pose pose_;
  rsoi::msg::Twist twist_;
  rsoi::msg::Wrench wrench_;
  OperatingState state_;
};

}  // namespace

RSOI_PLUGIN(MockRobot, "mock_robot", "1.0.0")
