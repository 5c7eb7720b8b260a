#pragma once
/// @file
/// Multi-estimator (Yamamoto 2011, Appendix A.2.4, after Morse's supervisory control): a grid of
/// fixed Kelvin-Voigt candidates (b_i, k_j); each one's error e_p = b_i xdot + k_j x - f feeds a
/// monitoring signal mu_p[n+1] = exp(-lambda T) mu_p[n] + |e_p[n+1]|^2, and the switching logic
/// reports the candidate with the least mu. Vectorised over all candidates with Eigen arrays,
/// allocated once at Configure; an update never allocates.

#include <Eigen/Core>

#include "rsoi/estimation/contact_session.hpp"
#include "rsoi/estimation/estimator_component.hpp"

namespace rsoi::estimation {

struct GridAxis {
  double min = 0.0;
  double max = 0.0;
  int count = 1;
  double At(int i) const { return count == 1 ? min : min + (max - min) * i / (count - 1); }
};

struct MultiEstimatorSettings {
  /// Dissertation grid sizes (41 x 193 = 7,913); the ranges are a reconstruction (the text's
  /// equation was lost): b in [-500, 500] N s/m (25 N s/m steps), k in [0, 38400] N/m (200 N/m).
  GridAxis damping{-500.0, 500.0, 41};
  GridAxis stiffness{0.0, 38400.0, 193};
  double lambda = 10.0;  ///< 1/s, monitoring-signal forgetting
  double period_s = 1e-3;
  Eigen::Vector2d initial = Eigen::Vector2d::Zero();  ///< reported before any data: the nearest candidate
};

class MultiEstimator {
 public:
  static constexpr int kParameters = 2;  ///< b, k
  /// Throws std::invalid_argument on an empty or inverted grid.
  void Configure(const MultiEstimatorSettings& s);
  void Reset();
  ModelUpdate Update(const Indentation& s);
  void Parameters(double* si) const {
    si[0] = b_[best_];
    si[1] = k_[best_];
  }
  double Stiffness() const { return k_[best_]; }
  double StiffnessIndex(double x_c) const { return k_[best_] * x_c; }
  Eigen::Index candidates() const { return b_.size(); }
  Eigen::Index best() const { return best_; }

 private:
  MultiEstimatorSettings s_;
  double forget_ = 0.99;
  Eigen::ArrayXd b_;
  Eigen::ArrayXd k_;
  Eigen::ArrayXd mu_;
  Eigen::Index best_ = 0;
  Eigen::Index initial_ = 0;
};

}  // namespace rsoi::estimation
