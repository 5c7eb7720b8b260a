// sim_arm: a simulated 3-DOF impedance-type haptic device (PHANToM Premium-like) with CRTK ports.
#include <algorithm>
#include <array>
#include <cstdio>

#include <rsoi/rsoi.hpp>

#include "arm_model.hpp"

namespace {

using rsoi::msg::OperatingState;
using rsoi::msg::StateCommand;

/// One kind of limit: counts episodes (runs of consecutive limited steps) and keeps the first
/// kMaxKept of them in fixed storage, so that stepping never allocates; they are logged, one line
/// each, at deactivation (logging allocates). The ports report every limited step as it happens.
struct LimitEpisodes {
  static constexpr std::size_t kMaxKept = 32;
  struct Episode {
    double begin_s = 0.0;
    double end_s = 0.0;
    double peak_n = 0.0;
  };
  bool active = false;
  std::uint64_t episodes = 0;
  std::uint64_t steps = 0;
  std::array<Episode, kMaxKept> kept{};
};

class SimArm final : public rsoi::Component {
 public:
  SimArm()
      : servo_cp_(DeclareInput<rsoi::msg::Pose>(
            "servo_cp", {.units = "m",
                         .doc = "Position set-point, tracked by the internal PD (CRTK servo_cp).",
                         .required = false})),
        servo_cf_(DeclareInput<rsoi::msg::Wrench>(
            "servo_cf", {.units = "N", .doc = "Commanded force (CRTK servo_cf).", .required = false})),
        state_command_(DeclareInput<StateCommand>(
            "state_command",
            {.units = "", .doc = "enable / disable / pause / resume (CRTK state_command).", .required = false})),
        external_wrench_(DeclareInput<rsoi::msg::Wrench>(
            "external_wrench", {.units = "N",
                                .doc = "Force of the environment (or the operator's hand) on the tool.",
                                .required = false})),
        measured_cp_(DeclareOutput<rsoi::msg::Pose>("measured_cp", {.units = "m", .doc = "Measured tool position."})),
        measured_cv_(
            DeclareOutput<rsoi::msg::Twist>("measured_cv", {.units = "m/s", .doc = "Measured tool velocity."})),
        measured_cf_(DeclareOutput<rsoi::msg::Wrench>(
            "measured_cf", {.units = "N", .doc = "Force the device applies (after the force limit)."})),
        requested_cf_(DeclareOutput<rsoi::msg::Wrench>(
            "requested_cf", {.units = "N", .doc = "Force the device was asked to apply (before the force limit)."})),
        workspace_contact_(DeclareOutput<rsoi::msg::ContactEvent>(
            "workspace_contact",
            {.units = "N", .doc = "At a workspace stop: where the episode began and the stop's force."})),
        operating_state_(
            DeclareOutput<OperatingState>("operating_state", {.units = "", .doc = "CRTK operating state."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    rsoi::sim_arm::ArmParameters p;
    p.mass_kg = config.Get<double>("mass_kg");
    p.damping_ns_per_m = config.Get<double>("damping_ns_per_m");
    p.max_force_n = config.Get<double>("max_force_n");
    p.workspace_min = config.Get<Eigen::Vector3d>("workspace_min");
    p.workspace_max = config.Get<Eigen::Vector3d>("workspace_max");
    if (!(p.workspace_min.array() < p.workspace_max.array()).all()) {
      config.Fail("workspace_max", "must exceed workspace_min on every axis");
    }
    model_ = rsoi::sim_arm::ArmModel(p);
    initial_ = config.Get<Eigen::Vector3d>("initial_position");
    if (!model_.Inside(initial_)) config.Fail("initial_position", "lies outside the workspace box");
    kp_ = config.Get<double>("kp_n_per_m");
    kd_ = config.Get<double>("kd_ns_per_m");
    start_enabled_ = config.Get<bool>("start_enabled");
    const std::string frame = config.Get<std::string>("frame_id");
    for (rsoi::msg::Header* h : Headers()) h->frame_id = frame;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    model_.Reset(initial_);
    state_.state = start_enabled_ ? OperatingState::State::kEnabled : OperatingState::State::kDisabled;
    state_.is_homed = true;
    force_ = wall_ = LimitEpisodes{};
    contact_.in_contact = false;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    if (state_command_.Read() == rsoi::ReadStatus::kNew) Apply(state_command_.value().command);
    const bool cp = servo_cp_.connected() && rsoi::IsFresh(servo_cp_.Read());
    const bool cf = servo_cf_.connected() && rsoi::IsFresh(servo_cf_.Read());
    // Commanded only when every connected command input is fresh; an arm with no command input
    // connected is a passive device moved by external_wrench alone.
    const bool any_command = servo_cp_.connected() || servo_cf_.connected();
    const bool commanded = (cp || !servo_cp_.connected()) && (cf || !servo_cf_.connected());
    const bool enabled = state_.state == OperatingState::State::kEnabled;
    if (!enabled || (any_command && !commanded)) {
      model_.Hold();
      report_ = {};
      EndEpisodes();
    } else {
      Eigen::Vector3d f_cmd = Eigen::Vector3d::Zero();
      if (cp) f_cmd += kp_ * (servo_cp_.value().position - model_.position()) - kd_ * model_.velocity();
      if (cf) f_cmd += servo_cf_.value().force;
      Eigen::Vector3d f_ext = Eigen::Vector3d::Zero();
      if (external_wrench_.connected() && rsoi::IsFresh(external_wrench_.Read()))
        f_ext = external_wrench_.value().force;
      const Eigen::Vector3d before = model_.position();
      report_ = model_.Step(f_cmd, f_ext, dt());
      Track(force_, report_.force_limited, report_.requested_force.norm());
      const bool wall_onset = report_.at_wall && !wall_.active;
      Track(wall_, report_.at_wall, report_.wall_force.norm());
      if (wall_onset) contact_.location = before;
    }
    Publish();
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    EndEpisodes();
    LogEpisodes(force_, "force limit");
    LogEpisodes(wall_, "workspace stop");
    return rsoi::CallbackReturn::kSuccess;
  }

  void OnSafeState() override {
    model_.Hold();
    report_ = {};
    state_.state = OperatingState::State::kFault;
    Publish();
  }

 private:
  void Apply(StateCommand::Command c) {
    using C = StateCommand::Command;
    if (state_.state == OperatingState::State::kFault) return;  // cleared by re-activation only
    if (c == C::kEnable || c == C::kResume) state_.state = OperatingState::State::kEnabled;
    if (c == C::kDisable) state_.state = OperatingState::State::kDisabled;
    if (c == C::kPause) state_.state = OperatingState::State::kPaused;
  }

  void Track(LimitEpisodes& e, bool limited, double magnitude_n) {
    const double now = rsoi::ToSeconds(Now());
    if (limited && !e.active) ++e.episodes;
    LimitEpisodes::Episode* ep =
        e.episodes > 0 && e.episodes <= LimitEpisodes::kMaxKept ? &e.kept[e.episodes - 1] : nullptr;
    if (limited) {
      ++e.steps;
      if (ep != nullptr && !e.active) *ep = {now, now, magnitude_n};
      if (ep != nullptr) ep->peak_n = std::max(ep->peak_n, magnitude_n);
    } else if (e.active && ep != nullptr) {
      ep->end_s = now;
    }
    e.active = limited;
  }

  void LogEpisodes(const LimitEpisodes& e, const char* what) {
    const std::size_t n = std::min<std::uint64_t>(e.episodes, LimitEpisodes::kMaxKept);
    for (std::size_t k = 0; k < n; ++k) {
      std::snprintf(line_, sizeof line_, "%s episode %zu: t=%.3f..%.3f s, peak %.3f N", what, k + 1, e.kept[k].begin_s,
                    e.kept[k].end_s, e.kept[k].peak_n);
      Log(rsoi::LogLevel::kWarn, line_);
    }
    std::snprintf(line_, sizeof line_, "%s: %llu episode(s), %llu step(s) this activation%s", what,
                  static_cast<unsigned long long>(e.episodes), static_cast<unsigned long long>(e.steps),
                  e.episodes > n ? " (only the first 32 listed)" : "");
    Log(e.episodes > 0 ? rsoi::LogLevel::kWarn : rsoi::LogLevel::kInfo, line_);
  }

  void EndEpisodes() {
    Track(force_, false, 0.0);
    Track(wall_, false, 0.0);
  }

  std::array<rsoi::msg::Header*, 6> Headers() {
    return {&pose_.header, &twist_.header, &wrench_.header, &requested_.header, &contact_.header, &state_.header};
  }

  void Publish() {
    const rsoi::TimeNs now = Now();
    ++seq_;
    for (rsoi::msg::Header* h : Headers()) {
      h->stamp_ns = now;
      h->seq = seq_;
    }
    pose_.position = model_.position();
    twist_.linear = model_.velocity();
    wrench_.force = report_.applied_force;
    requested_.force = report_.requested_force;
    contact_.in_contact = report_.at_wall;
    contact_.normal_force = report_.wall_force.norm();
    if (!report_.at_wall) contact_.location.setZero();
    state_.is_busy = report_.force_limited || report_.at_wall;
    measured_cp_.Write(pose_);
    measured_cv_.Write(twist_);
    measured_cf_.Write(wrench_);
    requested_cf_.Write(requested_);
    workspace_contact_.Write(contact_);
    operating_state_.Write(state_);
  }

  rsoi::InputPort<rsoi::msg::Pose>& servo_cp_;
  rsoi::InputPort<rsoi::msg::Wrench>& servo_cf_;
  rsoi::InputPort<StateCommand>& state_command_;
  rsoi::InputPort<rsoi::msg::Wrench>& external_wrench_;
  rsoi::OutputPort<rsoi::msg::Pose>& measured_cp_;
  rsoi::OutputPort<rsoi::msg::Twist>& measured_cv_;
  rsoi::OutputPort<rsoi::msg::Wrench>& measured_cf_;
  rsoi::OutputPort<rsoi::msg::Wrench>& requested_cf_;
  rsoi::OutputPort<rsoi::msg::ContactEvent>& workspace_contact_;
  rsoi::OutputPort<OperatingState>& operating_state_;
  rsoi::sim_arm::ArmModel model_;
  Eigen::Vector3d initial_ = Eigen::Vector3d::Zero();
  double kp_ = 0.0;
  double kd_ = 0.0;
  bool start_enabled_ = true;
  std::uint64_t seq_ = 0;
  rsoi::sim_arm::LimitReport report_;
  LimitEpisodes force_;
  LimitEpisodes wall_;
  char line_[200] = {};
  rsoi::msg::Pose pose_;
  rsoi::msg::Twist twist_;
  rsoi::msg::Wrench wrench_;
  rsoi::msg::Wrench requested_;
  rsoi::msg::ContactEvent contact_;
  OperatingState state_;
};

}  // namespace

RSOI_PLUGIN(SimArm, "sim_arm", "1.0.0")
