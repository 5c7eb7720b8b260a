#pragma once
/// @file
/// The component behind controller/transparent_3ch (Controller I) and controller/model_based
/// (Controller II): the ports, config, stale-input and divergence handling around TeleopLaw.
/// Like position_position it writes force commands (servo_cf) to both arms, and nothing at all
/// while an input is stale or absent, so the arms hold still.

#include <cstdint>

#include <rsoi/rsoi.hpp>

#include "rsoi/teleoperation/discrete.hpp"

namespace rsoi::teleoperation {

/// Zhat_e = b s + k along the push direction, from any estimator's TissueEstimate:
/// "kelvin_voigt" (parameters b, k), "hunt_crossley" (a0, k, lambda, n, x0) linearised at the
/// current indentation x = (p - contact_location).d + x0 as k_lin = n k x^(n-1), b_lin = lambda x^n,
/// otherwise the published `stiffness` (N/m) and no damping. Zero out of contact.
struct EnvironmentImpedance {
  double stiffness_n_per_m = 0.0;
  double damping_ns_per_m = 0.0;
  bool valid = false;  ///< false: non-finite or negative values (the caller keeps the previous one)
};
EnvironmentImpedance FromTissueEstimate(const msg::TissueEstimate& e, const Eigen::Vector3d& slave_position,
                                        const Eigen::Vector3d& axis);

class TeleoperationController : public Component {
 public:
  explicit TeleoperationController(ControllerKind kind);

 protected:
  CallbackReturn OnConfigure(const Config& config) override;
  CallbackReturn OnActivate() override;
  CallbackReturn OnDeactivate() override;
  StepResult OnStep() override;

 private:
  bool InputsFresh();
  void UpdateEnvironment(LawInput& in);
  void CountStale();

  ControllerKind kind_;
  InputPort<msg::Pose>& master_cp_;
  InputPort<msg::Twist>& master_cv_;
  InputPort<msg::Pose>& slave_cp_;
  InputPort<msg::Twist>& slave_cv_;
  InputPort<msg::Wrench>& slave_wrench_;
  InputPort<msg::TissueEstimate>* environment_ = nullptr;  ///< Controller II only
  OutputPort<msg::Wrench>& slave_cf_;
  OutputPort<msg::Wrench>& master_cf_;
  OutputPort<msg::Vector3>& error_;
  OutputPort<msg::Vector3>& rendered_;  ///< Zhat_e used this tick: (k, b, 0)

  TeleopLaw law_;
  Eigen::Vector3d master_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d slave_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_ = Eigen::Vector3d(0.0, 0.0, -1.0);
  double environment_scale_ = 1.0;
  double max_env_stiffness_ = 0.0;
  double max_error_m_ = 0.0;
  EnvironmentImpedance environment_now_;
  bool restart_ = true;
  bool stale_ = false;
  std::uint64_t stale_episodes_ = 0;
  std::uint64_t stale_steps_ = 0;
  std::uint64_t bad_estimates_ = 0;
  std::uint64_t clamped_estimates_ = 0;
  double first_stale_s_ = 0.0;
  std::uint64_t seq_ = 0;
  char line_[256] = {};
  msg::Wrench slave_msg_;
  msg::Wrench master_msg_;
  msg::Vector3 error_msg_;
  msg::Vector3 rendered_msg_;
};

}  // namespace rsoi::teleoperation
