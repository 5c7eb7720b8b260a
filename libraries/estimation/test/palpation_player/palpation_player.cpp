// test_palpation_player: a palpation every 1.3 s (0.2 s approach from 2 mm above at 10 mm/s,
// 0.8 s indenting at 5 mm/s plus a 0.5 mm 3 Hz sinusoid, 0.2 s lift, 0.1 s rest) of Hunt-Crossley
// tissue whose surface is z = 0; every second palpation has k = alternate_k.
#include <cmath>
#include <limits>
#include <random>

#include <rsoi/rsoi.hpp>

namespace {

class PalpationPlayer final : public rsoi::Component {
 public:
  PalpationPlayer()
      : position_(DeclareOutput<rsoi::msg::Pose>("position", {.units = "m"})),
        velocity_(DeclareOutput<rsoi::msg::Twist>("velocity", {.units = "m/s"})),
        force_(DeclareOutput<rsoi::msg::Wrench>("force", {.units = "N"})),
        contact_(DeclareOutput<rsoi::msg::ContactEvent>("contact", {.units = "m"})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& c) override {
    k_ = c.Get<double>("k");
    k2_ = c.Get<double>("alternate_k");
    lambda_ = c.Get<double>("lambda");
    n_ = c.Get<double>("n");
    noise_ = c.Get<double>("noise_n");
    nan_from_ = c.Get<double>("nan_from_s");
    nan_to_ = c.Get<double>("nan_to_s");
    seed_ = c.Get<std::uint64_t>("seed");
    return rsoi::CallbackReturn::kSuccess;
  }
  rsoi::CallbackReturn OnActivate() override {
    rng_.seed(seed_);
    previous_ = 0.0;
    contact_msg_ = {};
    return rsoi::CallbackReturn::kSuccess;
  }
  rsoi::StepResult OnStep() override {
    const double t = rsoi::ToSeconds(Now());
    const double period = 1.3;
    const auto cycle = static_cast<long>(std::floor(t / period));
    const double u = t - static_cast<double>(cycle) * period;
    double depth = -0.002;
    double rate = 0.0;
    if (u < 0.2) {
      depth = -0.002 + 0.01 * u;
      rate = 0.01;
    } else if (u < 1.0) {
      const double w = u - 0.2;
      depth = 0.005 * w + 0.0005 * std::sin(6 * M_PI * w);
      rate = 0.005 + 0.0005 * 6 * M_PI * std::cos(6 * M_PI * w);
    } else if (u < 1.2) {
      const double top = 0.004;  // depth at u = 1.0 (the sinusoid is back at 0)
      depth = top - (top + 0.002) * (u - 1.0) / 0.2;
      rate = -(top + 0.002) / 0.2;
    }
    const double k = cycle % 2 == 0 ? k_ : k2_;
    double f = 0.0;
    if (depth > 0.0) f = std::max(0.0, std::pow(depth, n_) * (k + lambda_ * k / k_ * rate));
    f += noise_ * gauss_(rng_);
    f = std::round(f * 320.0) / 320.0;
    const bool touching = previous_ * f > 0.002;
    previous_ = f;
    pose_.position = {0.01, 0.02, -depth};
    if (t >= nan_from_ && t < nan_to_) pose_.position.z() = std::numeric_limits<double>::quiet_NaN();
    if (touching && !contact_msg_.in_contact) contact_msg_.location = pose_.position;
    contact_msg_.in_contact = touching;
    contact_msg_.normal_force = f;
    twist_.linear = {0.0, 0.0, -rate};
    wrench_.force = {0.0, 0.0, f};
    pose_.header.stamp_ns = twist_.header.stamp_ns = wrench_.header.stamp_ns = contact_msg_.header.stamp_ns = Now();
    position_.Write(pose_);
    velocity_.Write(twist_);
    force_.Write(wrench_);
    contact_.Write(contact_msg_);
    return rsoi::StepResult::kOk;
  }

 private:
  rsoi::OutputPort<rsoi::msg::Pose>& position_;
  rsoi::OutputPort<rsoi::msg::Twist>& velocity_;
  rsoi::OutputPort<rsoi::msg::Wrench>& force_;
  rsoi::OutputPort<rsoi::msg::ContactEvent>& contact_;
  double k_ = 5000, k2_ = 5000, lambda_ = 50000, n_ = 1.5, noise_ = 0.003, nan_from_ = -1, nan_to_ = -1;
  std::uint64_t seed_ = 1;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  double previous_ = 0.0;
  rsoi::msg::Pose pose_;
  rsoi::msg::Twist twist_;
  rsoi::msg::Wrench wrench_;
  rsoi::msg::ContactEvent contact_msg_;
};

}  // namespace

RSOI_PLUGIN(PalpationPlayer, "test_palpation_player", "1.0.0")
