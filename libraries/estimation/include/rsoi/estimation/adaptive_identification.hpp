#pragma once
/// @file
/// Adaptive identification of Kelvin-Voigt f = b xdot + k x (Yamamoto 2011, Appendix A.2.3):
/// theta_dot = -Gamma phi (phi^T theta - f), Gamma > 0 a gain matrix, phi = [xdot, x],
/// discretised by forward Euler at the tick: theta += -T Gamma phi (phi^T theta - f). SI.

#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "rsoi/estimation/contact_session.hpp"
#include "rsoi/estimation/estimator_component.hpp"

namespace rsoi::estimation {

struct AdaptiveIdentificationSettings {
  Eigen::Matrix2d gain = Eigen::Vector2d(1e5, 1e6).asDiagonal();  ///< Gamma, for [b, k]
  Eigen::Vector2d theta0 = Eigen::Vector2d::Zero();               ///< initial [b, k] (SI)
  double period_s = 1e-3;
};

class AdaptiveIdentification {
 public:
  static constexpr int kParameters = 2;  ///< b, k
  /// Gamma must be symmetric positive definite (throws std::invalid_argument otherwise).
  void Configure(const AdaptiveIdentificationSettings& s) {
    if (!s.gain.allFinite() || !(s.gain - s.gain.transpose()).isZero(1e-12 * s.gain.norm())) {
      throw std::invalid_argument("gain_matrix: expected a symmetric matrix");
    }
    if (!(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(s.gain, Eigen::EigenvaluesOnly).eigenvalues().minCoeff() >
          0.0)) {
      throw std::invalid_argument("gain_matrix: expected a positive definite matrix");
    }
    if (!(s.period_s > 0.0)) throw std::invalid_argument("period: expected a number > 0");
    s_ = s;
    Reset();
  }
  void Reset() { theta_ = s_.theta0; }
  ModelUpdate Update(const Indentation& s) {
    const Eigen::Vector2d before = theta_;
    const Eigen::Vector2d phi(s.xdot, s.x);
    theta_ -= s_.period_s * s_.gain * phi * (phi.dot(theta_) - s.f);
    return {phi.dot(theta_), RelativeIncrement(theta_, before)};
  }
  void Parameters(double* si) const {
    si[0] = theta_[0];
    si[1] = theta_[1];
  }
  double Stiffness() const { return theta_[1]; }
  double StiffnessIndex(double x_c) const { return theta_[1] * x_c; }

 private:
  AdaptiveIdentificationSettings s_;
  Eigen::Vector2d theta_ = Eigen::Vector2d::Zero();
};

}  // namespace rsoi::estimation
