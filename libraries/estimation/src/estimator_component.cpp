#include "rsoi/estimation/estimator_component.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rsoi::estimation {

EstimatorComponent::EstimatorComponent(std::string model, std::vector<std::string> parameter_names)
    : position_(DeclareInput<msg::Pose>("position", {.units = "m", .doc = "Tool tip in the robot frame."})),
      velocity_(DeclareInput<msg::Twist>("velocity", {.units = "m/s", .doc = "Tool-tip velocity in the robot frame."})),
      force_(DeclareInput<msg::Wrench>("force", {.units = "N", .doc = "Measured force on the tool."})),
      contact_(DeclareInput<msg::ContactEvent>("contact", {.units = "m", .doc = "Contact onset and release."})),
      estimate_(
          DeclareOutput<msg::TissueEstimate>("estimate", {.units = "SI", .doc = "Tissue parameters, every tick."})) {
  msg_.model = std::move(model);
  msg_.parameters.assign(parameter_names.size(), 0.0);
  msg_.parameter_names = std::move(parameter_names);
}

CallbackReturn EstimatorComponent::OnConfigure(const Config& config) {
  AxisConfig axis;
  axis.push_direction = config.Get<Eigen::Vector3d>("palpation_axis");
  if (!(axis.push_direction.norm() > 1e-9)) config.Fail("palpation_axis", "expected a non-zero vector, got [0, 0, 0]");
  axis.from_force_at_contact = config.Get<bool>("axis_from_force_at_contact");
  axis.follow_force = config.Get<bool>("axis_follows_force");
  session_.Configure(axis);
  x_c_ = config.Get<double>("stiffness_index_depth_m");
  if (!(x_c_ > 0.0)) config.Fail("stiffness_index_depth_m", "expected a depth > 0 m, got " + std::to_string(x_c_));
  const double threshold = config.Get<double>("convergence_threshold");
  if (!(threshold > 0.0))
    config.Fail("convergence_threshold", "expected a number > 0, got " + std::to_string(threshold));
  const double window = config.Get<double>("convergence_window_s");
  if (!(window > 0.0)) config.Fail("convergence_window_s", "expected a duration > 0 s, got " + std::to_string(window));
  convergence_.Configure(threshold, static_cast<std::uint64_t>(std::ceil(window / dt() - 1e-9)));
  const double interval = config.Get<double>("log_interval_s");
  if (!(interval >= 0.0)) config.Fail("log_interval_s", "expected a duration >= 0 s, got " + std::to_string(interval));
  guard_.Configure(FromSeconds(interval));
  msg_.header.frame_id = config.Get<std::string>("frame_id");
  const std::string location = config.Get<std::string>("location", "contact");
  if (location != "contact" && location != "measured")
    config.Fail("location", "expected \"contact\" or \"measured\", got \"" + location + "\"");
  measured_location_ = location == "measured";
  ConfigureModel(config);
  return CallbackReturn::kSuccess;
}

CallbackReturn EstimatorComponent::OnActivate() {
  session_.Reset();
  convergence_.Reset();
  guard_.Reset();
  counters_ = {};
  ResetModel();
  Fill(false);
  msg_.residual = 0.0;
  msg_.contact_location.setZero();
  return CallbackReturn::kSuccess;
}

StepResult EstimatorComponent::OnStep() {
  const bool fresh =
      IsFresh(position_.Read()) & IsFresh(velocity_.Read()) & IsFresh(force_.Read()) & IsFresh(contact_.Read());
  if (!fresh) {
    if (session_.in_contact()) ++counters_.lost_inputs;
    Release();
    Publish();
    return StepResult::kOk;
  }
  const Eigen::Vector3d& p = position_.value().position;
  const Eigen::Vector3d& v = velocity_.value().linear;
  const Eigen::Vector3d& force = force_.value().force;
  const bool contact = contact_.value().in_contact;
  if (contact && !(p.allFinite() && v.allFinite() && force.allFinite())) {
    // Skipped and counted; an onset waits for the first finite sample.
    ++counters_.non_finite;
    if (guard_.Reject(Now())) {
      std::snprintf(log_line_, sizeof log_line_,
                    "non-finite input (position %s, velocity %s, force %s): sample skipped, %llu so far",
                    p.allFinite() ? "ok" : "bad", v.allFinite() ? "ok" : "bad", force.allFinite() ? "ok" : "bad",
                    static_cast<unsigned long long>(counters_.non_finite));
      Log(LogLevel::kWarn, log_line_);
    }
    Publish();
    return StepResult::kOk;
  }
  const SessionEvent event = session_.Update(contact, p, v, force);
  if (event == SessionEvent::kRelease) {
    Release();
  } else if (session_.in_contact()) {
    if (event == SessionEvent::kOnset) {
      ++counters_.palpations;
      convergence_.Reset();
      msg_.contact_location = session_.location();
    }
    const double index_before = msg_.stiffness_index;
    const double k_before = msg_.stiffness;
    const ModelUpdate u = UpdateModel(session_.indentation());
    ++counters_.updates;
    Fill(true);
    // "measured": the location is where the tool was when the estimate last changed (an
    // estimator that holds its estimate while unloading measured it there, not at release).
    if (measured_location_ && (msg_.stiffness_index != index_before || msg_.stiffness != k_before)) {
      msg_.contact_location = p;
    }
    bool finite = std::isfinite(u.f_hat) && std::isfinite(msg_.stiffness) && std::isfinite(msg_.stiffness_index);
    for (const double q : msg_.parameters) finite = finite && std::isfinite(q);
    if (finite) {
      msg_.converged = convergence_.Update(std::isfinite(u.relative_increment) ? u.relative_increment : 1.0);
      msg_.residual = std::abs(session_.indentation().f - u.f_hat);
    } else {
      ++counters_.diverged;
      ResetModel();
      convergence_.Reset();
      Fill(true);
      msg_.converged = false;
      msg_.residual = 0.0;
    }
  }
  Publish();
  return StepResult::kOk;
}

CallbackReturn EstimatorComponent::OnDeactivate() {
  std::string line = std::to_string(counters_.palpations) + " palpation(s), " + std::to_string(counters_.updates) +
                     " update(s), " + std::to_string(counters_.non_finite) + " non-finite sample(s) skipped, " +
                     std::to_string(counters_.diverged) + " diverged update(s) reset, " +
                     std::to_string(counters_.lost_inputs) + " palpation(s) ended by lost inputs";
  const std::string extra = Summary();
  if (!extra.empty()) line += "; " + extra;
  Log(counters_.non_finite + counters_.diverged > 0 ? LogLevel::kWarn : LogLevel::kInfo, line);
  return CallbackReturn::kSuccess;
}

void EstimatorComponent::OnSafeState() {
  Release();
  Publish();
}

void EstimatorComponent::Fill(bool in_contact) {
  Parameters(msg_.parameters.data());
  msg_.stiffness = Stiffness();
  msg_.stiffness_index = StiffnessIndex(x_c_);
  msg_.in_contact = in_contact;
}

// Out of contact the last palpation's estimate is held (in_contact = false) so a consumer that
// reads the latest value still sees what the palpation found; the model itself starts afresh.
void EstimatorComponent::Release() {
  if (session_.Release() == SessionEvent::kNone && !msg_.in_contact) return;
  msg_.in_contact = false;
  convergence_.Reset();
  ResetModel();
}

void EstimatorComponent::Publish() {
  ++seq_;
  msg_.header.stamp_ns = Now();
  msg_.header.seq = seq_;
  estimate_.Write(msg_);
}

}  // namespace rsoi::estimation
