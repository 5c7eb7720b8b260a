// position_position: the standard bilateral teleoperation controller. The slave tracks the
// (scaled) master position with a PD; the master is pulled toward the (unscaled) slave position
// with a PD, which is the operator's force feedback "in the PD sense" (Yamamoto 2011, 2.2 and 4.2.2;
// the C_s and C_m channels of the four-channel architecture with C2 = C3 = 0 by default).
#include <cstdio>

#include <rsoi/rsoi.hpp>

namespace {

class PositionPosition final : public rsoi::Component {
 public:
  PositionPosition()
      : master_cp_(DeclareInput<rsoi::msg::Pose>("master_cp", {.units = "m", .doc = "Master measured_cp."})),
        master_cv_(DeclareInput<rsoi::msg::Twist>("master_cv", {.units = "m/s", .doc = "Master measured_cv."})),
        slave_cp_(DeclareInput<rsoi::msg::Pose>("slave_cp", {.units = "m", .doc = "Slave measured_cp."})),
        slave_cv_(DeclareInput<rsoi::msg::Twist>("slave_cv", {.units = "m/s", .doc = "Slave measured_cv."})),
        slave_wrench_(DeclareInput<rsoi::msg::Wrench>(
            "slave_wrench", {.units = "N",
                             .doc = "Measured environment force on the slave tool (direct force channel).",
                             .required = false})),
        slave_cf_(DeclareOutput<rsoi::msg::Wrench>(
            "slave_servo_cf", {.units = "N", .doc = "Force command to the slave (its servo_cf)."})),
        master_cf_(DeclareOutput<rsoi::msg::Wrench>(
            "master_servo_cf", {.units = "N", .doc = "Force feedback to the master (its servo_cf)."})),
        error_(DeclareOutput<rsoi::msg::Vector3>("tracking_error",
                                                 {.units = "m", .doc = "Slave set-point minus slave position."})),
        slave_cp_out_(DeclareOutput<rsoi::msg::Pose>(
            "slave_servo_cp", {.units = "m",
                               .doc = "The slave's position set-point (scaled master position), for a "
                                      "position-controlled slave such as a dVRK PSM (its servo_cp)."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    scale_ = config.Get<double>("position_scale");
    slave_kp_ = config.Get<double>("slave_kp_n_per_m");
    slave_kd_ = config.Get<double>("slave_kd_ns_per_m");
    master_kp_ = config.Get<double>("master_kp_n_per_m");
    master_kd_ = config.Get<double>("master_kd_ns_per_m");
    force_gain_ = config.Get<double>("force_feedback_gain");
    master_origin_ = config.Get<Eigen::Vector3d>("master_origin");
    slave_origin_ = config.Get<Eigen::Vector3d>("slave_origin");
    const std::string frame = config.Get<std::string>("frame_id");
    slave_msg_.header.frame_id = master_msg_.header.frame_id = error_msg_.header.frame_id = frame;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    stale_ = false;
    stale_episodes_ = stale_steps_ = 0;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    if (stale_episodes_ > 0) {
      std::snprintf(line_, sizeof line_,
                    "position inputs stale or absent in %llu episode(s), %llu step(s), the first at t=%.3f s: no "
                    "commands sent then",
                    static_cast<unsigned long long>(stale_episodes_), static_cast<unsigned long long>(stale_steps_),
                    first_stale_s_);
      Log(rsoi::LogLevel::kInfo, line_);
    }
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    const bool mp = rsoi::IsFresh(master_cp_.Read());
    const bool mv = rsoi::IsFresh(master_cv_.Read());
    const bool sp = rsoi::IsFresh(slave_cp_.Read());
    const bool sv = rsoi::IsFresh(slave_cv_.Read());
    const bool fresh = mp && mv && sp && sv;
    const bool wrench = slave_wrench_.connected() && rsoi::IsFresh(slave_wrench_.Read());
    if (!fresh) {
      // No command is sent: both arms' servo_cf go stale and the arms hold (their safe behaviour).
      // Counted here, logged at deactivation (logging allocates; stepping must not).
      if (!stale_ && stale_episodes_++ == 0) first_stale_s_ = rsoi::ToSeconds(Now());
      ++stale_steps_;
      stale_ = true;
      return rsoi::StepResult::kOk;
    }
    stale_ = false;
    const Eigen::Vector3d xm = master_cp_.value().position - master_origin_;
    const Eigen::Vector3d xs = slave_cp_.value().position - slave_origin_;
    const Eigen::Vector3d vm = master_cv_.value().linear;
    const Eigen::Vector3d vs = slave_cv_.value().linear;
    // Slave: track scale * master. Master: track slave / scale (the same error, seen from the master).
    const Eigen::Vector3d e = scale_ * xm - xs;
    const Eigen::Vector3d e_dot = scale_ * vm - vs;
    slave_msg_.force = slave_kp_ * e + slave_kd_ * e_dot;
    master_msg_.force = -(master_kp_ * e + master_kd_ * e_dot) / scale_;
    // Optional direct force channel (C2): the environment's force on the slave, reflected.
    if (wrench) master_msg_.force += force_gain_ * slave_wrench_.value().force;
    error_msg_.value = e;
    setpoint_msg_.position = slave_origin_ + scale_ * xm;
    const rsoi::TimeNs now = Now();
    ++seq_;
    for (rsoi::msg::Header* h : {&slave_msg_.header, &master_msg_.header, &error_msg_.header, &setpoint_msg_.header}) {
      h->stamp_ns = now;
      h->seq = seq_;
    }
    slave_cf_.Write(slave_msg_);
    master_cf_.Write(master_msg_);
    error_.Write(error_msg_);
    slave_cp_out_.Write(setpoint_msg_);
    return rsoi::StepResult::kOk;
  }

 private:
  rsoi::InputPort<rsoi::msg::Pose>& master_cp_;
  rsoi::InputPort<rsoi::msg::Twist>& master_cv_;
  rsoi::InputPort<rsoi::msg::Pose>& slave_cp_;
  rsoi::InputPort<rsoi::msg::Twist>& slave_cv_;
  rsoi::InputPort<rsoi::msg::Wrench>& slave_wrench_;
  rsoi::OutputPort<rsoi::msg::Wrench>& slave_cf_;
  rsoi::OutputPort<rsoi::msg::Wrench>& master_cf_;
  rsoi::OutputPort<rsoi::msg::Vector3>& error_;
  rsoi::OutputPort<rsoi::msg::Pose>& slave_cp_out_;
  double scale_ = 1.0;
  double slave_kp_ = 0.0;
  double slave_kd_ = 0.0;
  double master_kp_ = 0.0;
  double master_kd_ = 0.0;
  double force_gain_ = 0.0;
  Eigen::Vector3d master_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d slave_origin_ = Eigen::Vector3d::Zero();
  bool stale_ = false;
  std::uint64_t stale_episodes_ = 0;
  std::uint64_t stale_steps_ = 0;
  double first_stale_s_ = 0.0;
  std::uint64_t seq_ = 0;
  char line_[160] = {};
  rsoi::msg::Wrench slave_msg_;
  rsoi::msg::Wrench master_msg_;
  rsoi::msg::Vector3 error_msg_;
  rsoi::msg::Pose setpoint_msg_;
};

}  // namespace

RSOI_PLUGIN(PositionPosition, "position_position", "1.0.0")
