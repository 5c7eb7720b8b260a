// signal_source: a seeded test signal on a Vector3 and a Wrench output.
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include <rsoi/rsoi.hpp>

namespace {

using rsoi::CallbackReturn;
using rsoi::StepResult;

class SignalSource final : public rsoi::Component {
 public:
  SignalSource()
      : vector3_(DeclareOutput<rsoi::msg::Vector3>("vector3", {.units = "as configured", .doc = "The signal."})),
        wrench_(DeclareOutput<rsoi::msg::Wrench>("wrench",
                                                 {.units = "N", .doc = "The signal as a force (torque zero)."})) {}

 protected:
  CallbackReturn OnConfigure(const rsoi::Config& config) override {
    const std::string shape = config.Get<std::string>("shape");
    shape_ = shape == "step"       ? Shape::kStep
             : shape == "ramp"     ? Shape::kRamp
             : shape == "constant" ? Shape::kConstant
             : shape == "noise"    ? Shape::kNoise
                                   : Shape::kSine;
    amplitude_ = config.Get<Eigen::Vector3d>("amplitude");
    offset_ = config.Get<Eigen::Vector3d>("offset");
    frequency_hz_ = config.Get<double>("frequency_hz");
    phase_ = config.Get<double>("phase_rad");
    step_time_s_ = config.Get<double>("step_time_s");
    noise_std_ = config.Get<double>("noise_std");
    seed_ = config.Get<std::uint64_t>("seed", seed());
    vector_msg_.header.frame_id = wrench_msg_.header.frame_id = config.Get<std::string>("frame_id");
    if (shape_ == Shape::kSine && frequency_hz_ * dt() > 0.5) {
      std::ostringstream msg;
      msg << "a " << frequency_hz_ << " Hz sine is above the Nyquist frequency (" << 0.5 / dt() << " Hz) of the "
          << 1.0 / dt() << " Hz trigger";
      config.Fail("frequency_hz", msg.str());
    }
    return CallbackReturn::kSuccess;
  }

  CallbackReturn OnActivate() override {
    rng_.seed(seed_);
    gauss_.reset();
    seq_ = 0;
    return CallbackReturn::kSuccess;
  }

  StepResult OnStep() override {
    const double t = rsoi::ToSeconds(Now());
    Eigen::Vector3d v = offset_;
    switch (shape_) {
      case Shape::kSine:
        v += amplitude_ * std::sin(2.0 * std::numbers::pi * frequency_hz_ * t + phase_);
        break;
      case Shape::kStep:
        if (t >= step_time_s_) v += amplitude_;
        break;
      case Shape::kRamp:
        v += amplitude_ * t;
        break;
      case Shape::kConstant:
        v += amplitude_;
        break;
      case Shape::kNoise:
        for (int i = 0; i < 3; ++i) v[i] += amplitude_[i] * gauss_(rng_);
        break;
    }
    if (noise_std_ > 0) {
      for (int i = 0; i < 3; ++i) v[i] += noise_std_ * gauss_(rng_);
    }
    vector_msg_.header.stamp_ns = wrench_msg_.header.stamp_ns = Now();
    vector_msg_.header.seq = wrench_msg_.header.seq = ++seq_;
    vector_msg_.value = v;
    vector3_.Write(vector_msg_);
    wrench_msg_.force = v;
    wrench_.Write(wrench_msg_);
    return StepResult::kOk;
  }

 private:
  enum class Shape { kSine, kStep, kRamp, kConstant, kNoise };

  rsoi::OutputPort<rsoi::msg::Vector3>& vector3_;
  rsoi::OutputPort<rsoi::msg::Wrench>& wrench_;
  Shape shape_ = Shape::kSine;
  Eigen::Vector3d amplitude_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();
  double frequency_hz_ = 1.0;
  double phase_ = 0.0;
  double step_time_s_ = 0.5;
  double noise_std_ = 0.0;
  std::uint64_t seed_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::uint64_t seq_ = 0;
  rsoi::msg::Vector3 vector_msg_;
  rsoi::msg::Wrench wrench_msg_;
};

}  // namespace

RSOI_PLUGIN(SignalSource, "signal_source", "1.0.0")
