#include "rsoi/teleoperation/controller_component.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace rsoi::teleoperation {

namespace {
int IndexOf(const msg::TissueEstimate& e, const char* name) {
  for (std::size_t i = 0; i < e.parameter_names.size() && i < e.parameters.size(); ++i) {
    if (e.parameter_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}
double Parameter(const msg::TissueEstimate& e, const char* name, double fallback) {
  const int i = IndexOf(e, name);
  return i < 0 ? fallback : e.parameters[static_cast<std::size_t>(i)];
}
}  // namespace

EnvironmentImpedance FromTissueEstimate(const msg::TissueEstimate& e, const Eigen::Vector3d& slave_position,
                                        const Eigen::Vector3d& axis) {
  EnvironmentImpedance z;
  z.valid = true;
  if (!e.in_contact) return z;
  if (e.model == "hunt_crossley") {
    const double k = Parameter(e, "k", 0.0), lambda = Parameter(e, "lambda", 0.0), n = Parameter(e, "n", 1.0);
    const double x = (slave_position - e.contact_location).dot(axis) + Parameter(e, "x0", 0.0);
    if (x > 0.0) {
      z.stiffness_n_per_m = n * k * std::pow(x, n - 1.0);
      z.damping_ns_per_m = lambda * std::pow(x, n);
    }
  } else if (IndexOf(e, "k") >= 0) {  // kelvin_voigt and the other linear models
    z.stiffness_n_per_m = Parameter(e, "k", 0.0);
    z.damping_ns_per_m = Parameter(e, "b", 0.0);
  } else {
    z.stiffness_n_per_m = e.stiffness;
  }
  z.valid = std::isfinite(z.stiffness_n_per_m) && std::isfinite(z.damping_ns_per_m);
  // A softening estimate (negative k or b) is not a passive environment: render none of it.
  z.stiffness_n_per_m = std::max(z.stiffness_n_per_m, 0.0);
  z.damping_ns_per_m = std::max(z.damping_ns_per_m, 0.0);
  return z;
}

TeleoperationController::TeleoperationController(ControllerKind kind)
    : kind_(kind),
      master_cp_(DeclareInput<msg::Pose>("master_cp", {.units = "m", .doc = "Master measured_cp."})),
      master_cv_(DeclareInput<msg::Twist>("master_cv", {.units = "m/s", .doc = "Master measured_cv."})),
      slave_cp_(DeclareInput<msg::Pose>("slave_cp", {.units = "m", .doc = "Slave measured_cp."})),
      slave_cv_(DeclareInput<msg::Twist>("slave_cv", {.units = "m/s", .doc = "Slave measured_cv."})),
      slave_wrench_(DeclareInput<msg::Wrench>(
          "slave_wrench", {.units = "N", .doc = "Measured force on the slave tool (the force sensor's wrench)."})),
      environment_(kind == ControllerKind::kII
                       ? &DeclareInput<msg::TissueEstimate>(
                             "environment", {.units = "SI", .doc = "Environment estimate of any estimator (Zhat_e)."})
                       : nullptr),
      slave_cf_(DeclareOutput<msg::Wrench>("slave_servo_cf",
                                           {.units = "N", .doc = "Force command to the slave (its servo_cf)."})),
      master_cf_(DeclareOutput<msg::Wrench>("master_servo_cf",
                                            {.units = "N", .doc = "Force command to the master (its servo_cf)."})),
      error_(DeclareOutput<msg::Vector3>("tracking_error", {.units = "m", .doc = "Master minus slave position."})),
      rendered_(DeclareOutput<msg::Vector3>(
          "rendered_impedance",
          {.units = "N/m, N s/m", .doc = "Zhat_e rendered this tick: (k, b, 0); zero for Controller I."})) {}

CallbackReturn TeleoperationController::OnConfigure(const Config& config) {
  LawSettings s;
  s.kind = kind_;
  s.alpha = config.Get<double>("alpha");
  s.beta = config.Get<double>("beta");
  s.gamma = config.Get<double>("gamma");
  s.acceleration_filter_s = config.Get<double>("acceleration_filter_s");
  s.plant.master_mass_kg = config.Get<double>("master_mass_kg");
  s.plant.master_damping_ns_per_m = config.Get<double>("master_damping_ns_per_m");
  s.plant.slave_mass_kg = config.Get<double>("slave_mass_kg");
  s.plant.slave_damping_ns_per_m = config.Get<double>("slave_damping_ns_per_m");
  s.plant.slave_kp_n_per_m = config.Get<double>("slave_kp_n_per_m");
  s.plant.slave_kd_ns_per_m = config.Get<double>("slave_kd_ns_per_m");
  if (kind_ == ControllerKind::kI) {
    s.plant.master_kp_n_per_m = config.Get<double>("master_kp_n_per_m");
    s.plant.master_kd_ns_per_m = config.Get<double>("master_kd_ns_per_m");
  } else {
    s.master_damping.floor_ns_per_m = config.Get<double>("added_master_damping_ns_per_m");
    s.master_damping.damping_ratio = config.Get<double>("master_damping_ratio");
    environment_scale_ = config.Get<double>("environment_scale");
    max_env_stiffness_ = config.Get<double>("max_environment_stiffness_n_per_m");
    axis_ = config.Get<Eigen::Vector3d>("palpation_axis");
    if (axis_.norm() < 1e-9) config.Fail("palpation_axis", "expected a non-zero direction, got [0, 0, 0]");
    axis_.normalize();
  }
  if (2.0 * s.acceleration_filter_s < dt()) {
    config.Fail("acceleration_filter_s", "expected at least half the trigger period (" + std::to_string(dt()) +
                                             " s), got " + std::to_string(s.acceleration_filter_s));
  }
  max_error_m_ = config.Get<double>("max_tracking_error_m");
  master_origin_ = config.Get<Eigen::Vector3d>("master_origin");
  slave_origin_ = config.Get<Eigen::Vector3d>("slave_origin");
  law_.Configure(s, dt() > 0.0 ? dt() : 0.001);
  const std::string frame = config.Get<std::string>("frame_id");
  slave_msg_.header.frame_id = master_msg_.header.frame_id = error_msg_.header.frame_id = frame;
  rendered_msg_.header.frame_id = frame;
  return CallbackReturn::kSuccess;
}

CallbackReturn TeleoperationController::OnActivate() {
  restart_ = true;
  stale_ = false;
  stale_episodes_ = stale_steps_ = bad_estimates_ = clamped_estimates_ = 0;
  environment_now_ = {};
  return CallbackReturn::kSuccess;
}

CallbackReturn TeleoperationController::OnDeactivate() {
  if (stale_episodes_ > 0) {
    std::snprintf(
        line_, sizeof line_,
        "inputs stale or absent in %llu episode(s), %llu step(s), the first at t=%.3f s: no commands sent then",
        static_cast<unsigned long long>(stale_episodes_), static_cast<unsigned long long>(stale_steps_),
        first_stale_s_);
    Log(LogLevel::kInfo, line_);
  }
  if (bad_estimates_ + clamped_estimates_ > 0) {
    std::snprintf(line_, sizeof line_,
                  "environment estimate: %llu non-finite sample(s) ignored (previous kept), %llu clamped to "
                  "max_environment_stiffness_n_per_m",
                  static_cast<unsigned long long>(bad_estimates_), static_cast<unsigned long long>(clamped_estimates_));
    Log(LogLevel::kWarn, line_);
  }
  return CallbackReturn::kSuccess;
}

bool TeleoperationController::InputsFresh() {
  bool fresh = IsFresh(master_cp_.Read());
  fresh = IsFresh(master_cv_.Read()) && fresh;
  fresh = IsFresh(slave_cp_.Read()) && fresh;
  fresh = IsFresh(slave_cv_.Read()) && fresh;
  fresh = IsFresh(slave_wrench_.Read()) && fresh;
  if (environment_ != nullptr) fresh = IsFresh(environment_->Read()) && fresh;
  return fresh;
}

void TeleoperationController::CountStale() {
  // Counted here, logged at deactivation (logging allocates; stepping must not).
  if (!stale_ && stale_episodes_++ == 0) first_stale_s_ = ToSeconds(Now());
  ++stale_steps_;
  stale_ = true;
  restart_ = true;  // the acceleration filters restart at rest when the inputs come back
}

void TeleoperationController::UpdateEnvironment(LawInput& in) {
  in.axis = axis_;
  if (environment_ == nullptr) return;
  const EnvironmentImpedance z = FromTissueEstimate(environment_->value(), slave_cp_.value().position, axis_);
  if (!z.valid) {
    ++bad_estimates_;
  } else {
    environment_now_ = z;
    environment_now_.stiffness_n_per_m *= environment_scale_;
    environment_now_.damping_ns_per_m *= environment_scale_;
    if (environment_now_.stiffness_n_per_m > max_env_stiffness_) {
      environment_now_.stiffness_n_per_m = max_env_stiffness_;
      ++clamped_estimates_;
    }
  }
  in.env_stiffness_n_per_m = environment_now_.stiffness_n_per_m;
  in.env_damping_ns_per_m = environment_now_.damping_ns_per_m;
}

StepResult TeleoperationController::OnStep() {
  if (!InputsFresh()) {
    CountStale();  // nothing is sent: both arms' servo_cf go stale and the arms hold
    return StepResult::kOk;
  }
  stale_ = false;
  LawInput in;
  in.master_position = master_cp_.value().position - master_origin_;
  in.master_velocity = master_cv_.value().linear;
  in.slave_position = slave_cp_.value().position - slave_origin_;
  in.slave_velocity = slave_cv_.value().linear;
  in.tool_force = slave_wrench_.value().force;
  UpdateEnvironment(in);
  if (restart_) {
    law_.Reset(in);
    restart_ = false;
  }
  const LawOutput out = law_.Step(in);
  const double err = out.tracking_error.norm();
  if (!(err <= max_error_m_) || !out.slave_force.allFinite() || !out.master_force.allFinite()) {
    // Divergence (or non-finite input): stop commanding. The runtime moves this instance to
    // `error`; the arms' servo_cf go stale and they hold.
    std::snprintf(line_, sizeof line_,
                  "loop diverging at t=%.3f s: tracking error %.4f m exceeds max_tracking_error_m %.4f m "
                  "(alpha %.2f, beta %.2f); commands stopped, the arms hold",
                  ToSeconds(Now()), err, max_error_m_, law_.settings().alpha, law_.settings().beta);
    throw std::runtime_error(line_);
  }
  slave_msg_.force = out.slave_force;
  master_msg_.force = out.master_force;
  error_msg_.value = out.tracking_error;
  rendered_msg_.value = {in.env_stiffness_n_per_m, in.env_damping_ns_per_m, 0.0};
  const TimeNs now = Now();
  ++seq_;
  for (msg::Header* h : {&slave_msg_.header, &master_msg_.header, &error_msg_.header, &rendered_msg_.header}) {
    h->stamp_ns = now;
    h->seq = seq_;
  }
  slave_cf_.Write(slave_msg_);
  master_cf_.Write(master_msg_);
  error_.Write(error_msg_);
  rendered_.Write(rendered_msg_);
  return StepResult::kOk;
}

}  // namespace rsoi::teleoperation
