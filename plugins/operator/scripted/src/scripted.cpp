// scripted: an operator's hand on the master. The hand follows a scripted trajectory (move,
// palpate, raster-palpate, trace, free movement) and is a stiff spring-damper from that desired
// position to the master's handle; the force it applies goes to the master's external_wrench.
#include <cstdio>

#include <rsoi/rsoi.hpp>

#include "hand.hpp"

namespace {

class Scripted final : public rsoi::Component {
 public:
  Scripted()
      : master_cp_(DeclareInput<rsoi::msg::Pose>("master_cp",
                                                 {.units = "m", .doc = "Master measured_cp (where the handle is)."})),
        master_cv_(DeclareInput<rsoi::msg::Twist>("master_cv",
                                                  {.units = "m/s", .doc = "Master measured_cv.", .required = false})),
        felt_cf_(DeclareInput<rsoi::msg::Wrench>(
            "felt_cf",
            {.units = "N", .doc = "Force the master applies to the hand (its measured_cf).", .required = false})),
        hand_wrench_(DeclareOutput<rsoi::msg::Wrench>(
            "hand_wrench", {.units = "N", .doc = "Force of the hand on the master (to its external_wrench)."})),
        desired_cp_(DeclareOutput<rsoi::msg::Pose>("desired_cp", {.units = "m", .doc = "Where the hand means to be."})),
        palpation_(DeclareOutput<rsoi::msg::ContactEvent>(
            "palpation",
            {.units = "N",
             .doc = "In contact between feeling the surface and lifting; where it was felt; the felt force."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    stiffness_ = config.Get<double>("hand_stiffness_n_per_m");
    damping_ = config.Get<double>("hand_damping_ns_per_m");
    contact_force_ = config.Get<double>("contact_force_n");
    trace_gain_ = config.Get<double>("trace_gain_mps_per_n");
    coupling_ = config.Get<double>("coupling_stiffness_n_per_m");
    script_ = rsoi::scripted_operator::ParseScript(config, config.Get<std::uint64_t>("seed", seed()));
    runner_ = rsoi::scripted_operator::ScriptRunner(&script_, coupling_);
    const std::string frame = config.Get<std::string>("frame_id");
    wrench_.header.frame_id = desired_.header.frame_id = contact_.header.frame_id = frame;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    runner_ = rsoi::scripted_operator::ScriptRunner(&script_, coupling_);
    previous_.setZero();
    touches_ = missed_ = 0;
    stale_steps_ = 0;
    first_miss_s_ = 0.0;
    done_s_ = -1.0;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    const bool have_cp = rsoi::IsFresh(master_cp_.Read());
    const bool have_cv = master_cv_.connected() && rsoi::IsFresh(master_cv_.Read());
    const bool have_felt = felt_cf_.connected() && rsoi::IsFresh(felt_cf_.Read());
    if (!have_cp) {
      // The hand lets go and the script waits until it sees the handle again.
      ++stale_steps_;
      wrench_.force.setZero();
      Publish(false);
      return rsoi::StepResult::kOk;
    }
    const Eigen::Vector3d handle = master_cp_.value().position;
    if (!runner_.started()) {
      runner_.Start(handle);
      previous_ = handle;
    }
    const double felt_up = have_felt ? felt_cf_.value().force.z() : 0.0;
    const auto ev = runner_.Advance(handle, felt_up, contact_force_, trace_gain_, dt());
    Report(ev);
    const Eigen::Vector3d v_desired = (runner_.desired() - previous_) / dt();
    previous_ = runner_.desired();
    const Eigen::Vector3d v_handle = have_cv ? master_cv_.value().linear : Eigen::Vector3d::Zero();
    wrench_.force = stiffness_ * (runner_.desired() - handle) + damping_ * (v_desired - v_handle);
    contact_.normal_force = felt_up;
    Publish(true);
    return rsoi::StepResult::kOk;
  }

 private:
  /// Counted while stepping, logged at deactivation (logging allocates; stepping must not). The
  /// palpation port reports each touch as it happens.
  void Report(const rsoi::scripted_operator::HandEvents& ev) {
    if (ev.contact_found) ++touches_;
    if (ev.no_contact) {
      if (missed_++ == 0) first_miss_s_ = rsoi::ToSeconds(Now());
    }
    if (ev.script_done) done_s_ = rsoi::ToSeconds(Now());
  }

  rsoi::CallbackReturn OnDeactivate() override {
    std::snprintf(line_, sizeof line_,
                  "%d contact(s) felt; %d descent(s) found nothing; %llu step(s) with master_cp stale or absent (hand "
                  "off); script %s",
                  touches_, missed_, static_cast<unsigned long long>(stale_steps_),
                  done_s_ >= 0 ? "finished" : "not finished");
    Log(missed_ > 0 ? rsoi::LogLevel::kWarn : rsoi::LogLevel::kInfo, line_);
    if (missed_ > 0) {
      std::snprintf(line_, sizeof line_, "the first descent that found nothing ended at t=%.3f s", first_miss_s_);
      Log(rsoi::LogLevel::kWarn, line_);
    }
    return rsoi::CallbackReturn::kSuccess;
  }

  void Publish(bool hand_on) {
    const rsoi::TimeNs now = Now();
    ++seq_;
    for (rsoi::msg::Header* h : {&wrench_.header, &desired_.header, &contact_.header}) {
      h->stamp_ns = now;
      h->seq = seq_;
    }
    desired_.position = runner_.desired();
    contact_.in_contact = hand_on && runner_.in_contact();
    contact_.location = runner_.contact_location();
    hand_wrench_.Write(wrench_);
    desired_cp_.Write(desired_);
    palpation_.Write(contact_);
  }

  rsoi::InputPort<rsoi::msg::Pose>& master_cp_;
  rsoi::InputPort<rsoi::msg::Twist>& master_cv_;
  rsoi::InputPort<rsoi::msg::Wrench>& felt_cf_;
  rsoi::OutputPort<rsoi::msg::Wrench>& hand_wrench_;
  rsoi::OutputPort<rsoi::msg::Pose>& desired_cp_;
  rsoi::OutputPort<rsoi::msg::ContactEvent>& palpation_;
  double stiffness_ = 0.0;
  double damping_ = 0.0;
  double contact_force_ = 0.0;
  double trace_gain_ = 0.0;
  double coupling_ = 0.0;
  rsoi::scripted_operator::Script script_;
  rsoi::scripted_operator::ScriptRunner runner_;
  int touches_ = 0;
  int missed_ = 0;
  std::uint64_t stale_steps_ = 0;
  double first_miss_s_ = 0.0;
  double done_s_ = -1.0;
  Eigen::Vector3d previous_ = Eigen::Vector3d::Zero();
  std::uint64_t seq_ = 0;
  char line_[200] = {};
  rsoi::msg::Wrench wrench_;
  rsoi::msg::Pose desired_;
  rsoi::msg::ContactEvent contact_;
};

}  // namespace

RSOI_PLUGIN(Scripted, "scripted", "1.0.0")
