#pragma once
/// @file
/// The part every online tissue estimator shares: its ports, the contact session (start at
/// onset, palpated point fixed at onset, re-initialise at release), the non-finite input guard,
/// the convergence monitor and the TissueEstimate it publishes every tick. A plugin derives from
/// EstimatorComponent and supplies the model: configure, reset, one update, its parameters in SI.
///
/// Ports (the same for every estimator, so they are interchangeable in a manifest):
///   inputs  position (rsoi.msg.Pose/1, m), velocity (rsoi.msg.Twist/1, m/s),
///           force (rsoi.msg.Wrench/1, N), contact (rsoi.msg.ContactEvent/1);
///   output  estimate (rsoi.msg.TissueEstimate/1), every tick.

#include <cstdint>
#include <string>
#include <vector>

#include <rsoi/rsoi.hpp>

#include "rsoi/estimation/contact_session.hpp"
#include "rsoi/estimation/convergence.hpp"
#include "rsoi/estimation/input_guard.hpp"

namespace rsoi::estimation {

/// What one model update gives back.
struct ModelUpdate {
  double f_hat = 0.0;               ///< the model's force at this sample, after the update (N)
  double relative_increment = 0.0;  ///< |theta_n - theta_{n-1}| / |theta_n|, for convergence
};

/// |a - b| / max(|a|, tiny): the increment measure the convergence monitor reads.
template <class V>
double RelativeIncrement(const V& now, const V& before) {
  const double scale = now.norm();
  return (now - before).norm() / (scale > 1e-12 ? scale : 1e-12);
}

class EstimatorComponent : public Component {
 public:
  /// Counters, for tests and the deactivation log line.
  struct Counters {
    std::uint64_t updates = 0;      ///< model updates in contact
    std::uint64_t non_finite = 0;   ///< ticks whose position, velocity or force was not finite
    std::uint64_t diverged = 0;     ///< updates whose result was not finite (model reset)
    std::uint64_t palpations = 0;   ///< contact onsets
    std::uint64_t lost_inputs = 0;  ///< palpations ended because an input went stale or absent
  };
  const Counters& counters() const { return counters_; }

 protected:
  EstimatorComponent(std::string model, std::vector<std::string> parameter_names);

  /// Model configuration; throw through config.Fail for bad values.
  virtual void ConfigureModel(const Config& config) = 0;
  /// Back to the initial parameters (activation and every release).
  virtual void ResetModel() = 0;
  /// One update with a finite sample in contact (called from the onset tick on).
  virtual ModelUpdate UpdateModel(const Indentation& s) = 0;
  /// The current parameters in SI, in the order of the parameter names.
  virtual void Parameters(double* si) const = 0;
  /// Stiffness in SI (N/m, or N/m^n for Hunt-Crossley's k) and the index K = k x_c^n (N).
  virtual double Stiffness() const = 0;
  virtual double StiffnessIndex(double x_c) const = 0;
  /// Extra words for the deactivation log line (may allocate; not called in OnStep).
  virtual std::string Summary() const { return {}; }

  CallbackReturn OnConfigure(const Config& config) final;
  CallbackReturn OnActivate() final;
  StepResult OnStep() final;
  CallbackReturn OnDeactivate() override;
  void OnSafeState() override;

 private:
  void Fill(bool in_contact);
  void Publish();
  void Release();

  InputPort<msg::Pose>& position_;
  InputPort<msg::Twist>& velocity_;
  InputPort<msg::Wrench>& force_;
  InputPort<msg::ContactEvent>& contact_;
  OutputPort<msg::TissueEstimate>& estimate_;

  ContactSession session_;
  ConvergenceMonitor convergence_;
  NonFiniteGuard guard_;
  Counters counters_;
  double x_c_ = 0.003;
  bool measured_location_ = false;  // contact_location follows the tool while the estimate changes
  std::uint64_t seq_ = 0;
  msg::TissueEstimate msg_;
  char log_line_[160] = {};
};

}  // namespace rsoi::estimation
