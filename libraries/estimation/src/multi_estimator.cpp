#include "rsoi/estimation/multi_estimator.hpp"

#include <cmath>
#include <stdexcept>

namespace rsoi::estimation {

void MultiEstimator::Configure(const MultiEstimatorSettings& s) {
  for (const GridAxis* a : {&s.damping, &s.stiffness}) {
    if (a->count < 1) throw std::invalid_argument("grid: expected count >= 1");
    if (!(a->max >= a->min)) throw std::invalid_argument("grid: expected max >= min");
  }
  if (!(s.lambda >= 0.0)) throw std::invalid_argument("monitor_lambda: expected a number >= 0");
  s_ = s;
  forget_ = std::exp(-s.lambda * s.period_s);
  const Eigen::Index m = static_cast<Eigen::Index>(s.damping.count) * s.stiffness.count;
  b_.resize(m);
  k_.resize(m);
  mu_.resize(m);
  Eigen::Index p = 0;
  for (int i = 0; i < s.damping.count; ++i) {
    for (int j = 0; j < s.stiffness.count; ++j, ++p) {
      b_[p] = s.damping.At(i);
      k_[p] = s.stiffness.At(j);
    }
  }
  ((b_ - s.initial[0]).square() + (k_ - s.initial[1]).square()).minCoeff(&initial_);
  Reset();
}

void MultiEstimator::Reset() {
  mu_.setZero();
  best_ = initial_;
}

ModelUpdate MultiEstimator::Update(const Indentation& s) {
  const Eigen::Index before = best_;
  mu_ = forget_ * mu_ + (b_ * s.xdot + k_ * s.x - s.f).square();
  mu_.minCoeff(&best_);
  const Eigen::Vector2d now(b_[best_], k_[best_]);
  const Eigen::Vector2d was(b_[before], k_[before]);
  return {b_[best_] * s.xdot + k_[best_] * s.x, RelativeIncrement(now, was)};
}

}  // namespace rsoi::estimation
