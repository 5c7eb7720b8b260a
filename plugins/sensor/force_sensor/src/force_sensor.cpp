// force_sensor: an ATI Nano17-like force sensor on the true wrench (bias, seeded Gaussian noise,
// quantisation, saturation) and contact detection: by default debounced with hysteresis (onset
// once the force along the palpation axis stays above contact_on_n, release once it stays below
// contact_off_n, each for contact_debounce_samples samples); or the dissertation's rule (2.3),
// contact while the product of the previous and current force exceeds 0.002 N^2.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <rsoi/rsoi.hpp>

namespace {

class ForceSensor final : public rsoi::Component {
 public:
  ForceSensor()
      : truth_(DeclareInput<rsoi::msg::Wrench>("truth", {.units = "N", .doc = "The true wrench on the tool."})),
        tool_pose_(DeclareInput<rsoi::msg::Pose>(
            "tool_pose", {.units = "m", .doc = "Tool-tip pose, for the contact location.", .required = false})),
        wrench_(DeclareOutput<rsoi::msg::Wrench>("wrench", {.units = "N", .doc = "Measured wrench."})),
        contact_(DeclareOutput<rsoi::msg::ContactEvent>("contact", {.units = "m", .doc = "Detected contact."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    bias_ = config.Get<Eigen::Vector3d>("bias_n");
    noise_ = config.Get<Eigen::Vector3d>("noise_std_n");
    resolution_ = config.Get<double>("resolution_n");
    range_ = config.Get<Eigen::Vector3d>("range_n");
    if (noise_.minCoeff() < 0.0) config.Fail("noise_std_n", "expected three numbers >= 0");
    if (range_.minCoeff() <= 0.0) config.Fail("range_n", "expected three numbers > 0");
    axis_ = config.Get<Eigen::Vector3d>("palpation_axis");
    if (!(axis_.norm() > 1e-9)) config.Fail("palpation_axis", "expected a non-zero vector, got [0, 0, 0]");
    axis_.normalize();
    threshold_ = config.Get<double>("contact_threshold_n2");
    const std::string rule = config.Get<std::string>("contact_rule");
    if (rule != "hysteresis" && rule != "product") {
      config.Fail("contact_rule", "expected \"hysteresis\" or \"product\", got \"" + rule + "\"");
    }
    hysteresis_ = rule == "hysteresis";
    on_n_ = config.Get<double>("contact_on_n");
    off_n_ = config.Get<double>("contact_off_n");
    if (!(off_n_ < on_n_)) {
      config.Fail("contact_off_n", "expected a force below contact_on_n (" + std::to_string(on_n_) + " N), got " +
                                       std::to_string(off_n_) + " N");
    }
    debounce_ = config.Get<int>("contact_debounce_samples");
    seed_ = config.Get<std::uint64_t>("seed", seed());
    wrench_msg_.header.frame_id = contact_msg_.header.frame_id = config.Get<std::string>("frame_id");
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    rng_.seed(seed_);
    gauss_.reset();
    previous_axial_ = 0.0;
    in_contact_ = false;
    run_ = 0;
    contact_msg_.location.setZero();
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    const bool fresh = rsoi::IsFresh(truth_.Read());
    const bool pose_fresh = rsoi::IsFresh(tool_pose_.Read());
    const rsoi::msg::Wrench& t = truth_.value();
    const bool usable = fresh && t.force.allFinite() && t.torque.allFinite();
    Eigen::Vector3d f = usable ? t.force : Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i)
      f[i] = Measure(f[i] + bias_[i] + (noise_[i] > 0 ? noise_[i] * gauss_(rng_) : 0.0), range_[i]);
    const double axial = f.dot(axis_);
    const bool touching = Detect(axial);
    if (touching && !in_contact_) {
      contact_msg_.location =
          pose_fresh && tool_pose_.value().position.allFinite() ? tool_pose_.value().position : Eigen::Vector3d::Zero();
    }
    in_contact_ = touching;
    previous_axial_ = axial;
    Publish(f, usable ? t.torque : Eigen::Vector3d::Zero(), axial);
    return rsoi::StepResult::kOk;
  }

  void OnSafeState() override {
    in_contact_ = false;
    previous_axial_ = 0.0;
    run_ = 0;
    Publish(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0);
  }

 private:
  // The contact flag after this sample. Hysteresis: a change needs `debounce_` consecutive samples
  // beyond the other threshold (above on_n_ to start, below off_n_ to end).
  bool Detect(double axial) {
    if (!hysteresis_) return previous_axial_ * axial > threshold_;
    const bool beyond = in_contact_ ? axial < off_n_ : axial > on_n_;
    run_ = beyond ? run_ + 1 : 0;
    if (run_ < debounce_) return in_contact_;
    run_ = 0;
    return !in_contact_;
  }

  // Quantised to the resolution and clipped to the range, as the DAQ reports it.
  double Measure(double f, double range) const {
    const double q = resolution_ > 0.0 ? resolution_ * std::round(f / resolution_) : f;
    return std::clamp(q, -range, range);
  }

  void Publish(const Eigen::Vector3d& force, const Eigen::Vector3d& torque, double axial) {
    ++seq_;
    wrench_msg_.header.stamp_ns = contact_msg_.header.stamp_ns = Now();
    wrench_msg_.header.seq = contact_msg_.header.seq = seq_;
    wrench_msg_.force = force;
    wrench_msg_.torque = torque;
    contact_msg_.in_contact = in_contact_;
    contact_msg_.normal_force = axial;
    wrench_.Write(wrench_msg_);
    contact_.Write(contact_msg_);
  }

  rsoi::InputPort<rsoi::msg::Wrench>& truth_;
  rsoi::InputPort<rsoi::msg::Pose>& tool_pose_;
  rsoi::OutputPort<rsoi::msg::Wrench>& wrench_;
  rsoi::OutputPort<rsoi::msg::ContactEvent>& contact_;
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d noise_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d range_ = Eigen::Vector3d::Constant(25.0);
  Eigen::Vector3d axis_ = Eigen::Vector3d::UnitZ();
  double resolution_ = 0.0;
  double threshold_ = 0.002;
  bool hysteresis_ = true;
  double on_n_ = 0.045;
  double off_n_ = 0.02;
  int debounce_ = 2;
  int run_ = 0;
  std::uint64_t seed_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  double previous_axial_ = 0.0;
  bool in_contact_ = false;
  std::uint64_t seq_ = 0;
  rsoi::msg::Wrench wrench_msg_;
  rsoi::msg::ContactEvent contact_msg_;
};

}  // namespace

RSOI_PLUGIN(ForceSensor, "force_sensor", "1.0.0")
