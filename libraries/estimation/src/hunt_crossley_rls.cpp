#include "rsoi/estimation/hunt_crossley_rls.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rsoi::estimation {

void HuntCrossleyRls::Configure(const HuntCrossleySettings& s) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(s.beta1 > 0.0 && s.beta1 <= 1.0, "beta1: expected a forgetting factor in (0, 1]");
  require(s.beta2 > 0.0 && s.beta2 <= 1.0, "beta2: expected a forgetting factor in (0, 1]");
  require(s.p0_1.minCoeff() > 0.0 && s.p0_2 > 0.0, "p0: expected a number > 0");
  require(s.unit_m > 0.0, "working_unit_m: expected a length > 0");
  require(s.offset_samples >= 1, "offset_samples: expected an integer >= 1");
  require(!s.warm_start || s.compensate_contact_offset, "warm_start: needs compensate_contact_offset");
  require(!s.warm_start || s.k > 0.0, "warm_start: needs an initial k > 0");
  require(s.n_min > 0.0 && s.n_min < s.n_max, "n_range: expected 0 < min < max");
  require(s.n >= s.n_min && s.n <= s.n_max, "initial n: expected a value inside n_range");
  require(std::isfinite(s.a0) && std::isfinite(s.k) && std::isfinite(s.lambda), "initial: expected finite numbers");
  s_ = s;
  const double k_w = s.k * std::pow(s.unit_m, s.n);
  const double lambda_w = s.lambda * std::pow(s.unit_m, s.n + 1.0);
  gamma1_.Configure(s.beta1, Eigen::Vector3d(s.a0, k_w, lambda_w), s.p0_1);
  gamma1_.BoundCovariance(s.p0_1.sum());
  damping_ratio_ = s.k > 0.0 ? lambda_w / k_w : 0.0;
  gamma2_.Configure(s.beta2, Eigen::Matrix<double, 1, 1>(s.n), s.p0_2);
  Reset();
}

void HuntCrossleyRls::Reset() {
  gamma1_.Reset();
  gamma2_.Reset();
  x0_ = 0.0;
  offset_sum_ = 0.0;
  offset_count_ = 0;
  fit_.setZero();
}

void HuntCrossleyRls::UpdateOffset(const Indentation& s) {
  if (!s_.compensate_contact_offset || offset_count_ >= s_.offset_samples) return;
  const Eigen::Vector3d& t = gamma1_.theta();
  const double resistance = t[1] + t[2] * s.xdot / s_.unit_m;
  const double pushing = s.f - t[0];
  if (!(resistance > 0.0) || !(pushing > 0.0)) return;
  const double x = s.x / s_.unit_m;
  const double x_dot = s.xdot / s_.unit_m;
  const double implied = std::pow(pushing / resistance, 1.0 / gamma2_.theta()[0]) - x;
  offset_sum_ += implied > 0.0 ? implied : 0.0;
  ++offset_count_;
  x0_ = offset_sum_ / offset_count_;
  // The damping factor (1 + r xdot), r = lambda / k of the initial values, is divided out: the
  // slave decelerates after impact, and a slope falling with xdot overestimated x0 (k ~5 % low).
  const double damping = 1.0 + damping_ratio_ * x_dot;
  const double g = damping > 0.0 ? std::pow(std::max(s.f - s_.a0, 0.0) / damping, 1.0 / s_.n) : 0.0;
  fit_ += Eigen::Vector4d(x, g, x * g, x * x);
  if (offset_count_ < s_.offset_samples) return;
  const double m = offset_count_;
  const double slope = (m * fit_[2] - fit_[0] * fit_[1]) / (m * fit_[3] - fit_[0] * fit_[0]);
  const double intercept = (fit_[1] - slope * fit_[0]) / m;
  if (!(slope > 0.0 && intercept >= 0.0 && std::isfinite(intercept / slope))) return;
  x0_ = intercept / slope;
  if (!s_.warm_start) return;
  // slope^n = k, the damping factor having been divided out; lambda = r k.
  const double k = std::pow(slope, s_.n);
  if (!(k > 0.0) || !std::isfinite(k)) return;
  gamma1_.Restart(Eigen::Vector3d(gamma1_.initial()[0], k, damping_ratio_ * k));
  ++skips_.warm_starts;
}

ModelUpdate HuntCrossleyRls::Update(const Indentation& s) {
  const Eigen::Vector3d theta1_before = gamma1_.theta();
  const double n_before = gamma2_.theta()[0];
  UpdateOffset(s);
  const double x = s.x / s_.unit_m + x0_;
  const double xdot = s.xdot / s_.unit_m;
  if (!(x > 0.0)) {
    ++skips_.not_indented;
    return {theta1_before[0], 0.0};
  }
  const double xn = std::pow(x, n_before);
  gamma1_.Update(Eigen::Vector3d(1.0, xn, xn * xdot), s.f);
  const Eigen::Vector3d& t = gamma1_.theta();
  const double resistance = t[1] + t[2] * xdot;
  const double argument = resistance > 0.0 ? (s.f - t[0]) / resistance : -1.0;
  if (x > s_.min_log_depth_m / s_.unit_m && argument > 0.0) {
    gamma2_.Update(Eigen::Matrix<double, 1, 1>(std::log(x)), std::log(argument));
    const double n = gamma2_.theta()[0];
    if (n < s_.n_min || n > s_.n_max) {
      gamma2_.Set(0, n < s_.n_min ? s_.n_min : s_.n_max);
      ++skips_.n_clamped;
    }
  } else {
    ++skips_.log_guard;
  }
  const double n = gamma2_.theta()[0];
  const Eigen::Vector4d now(t[0], t[1], t[2], n);
  const Eigen::Vector4d before(theta1_before[0], theta1_before[1], theta1_before[2], n_before);
  return {t[0] + resistance * std::pow(x, n), RelativeIncrement(now, before)};
}

void HuntCrossleyRls::Parameters(double* si) const {
  const Eigen::Vector3d& t = gamma1_.theta();
  const double n = gamma2_.theta()[0];
  si[0] = t[0];
  si[1] = t[1] * std::pow(s_.unit_m, -n);
  si[2] = t[2] * std::pow(s_.unit_m, -(n + 1.0));
  si[3] = n;
  si[4] = x0_ * s_.unit_m;
}

double HuntCrossleyRls::Stiffness() const { return gamma1_.theta()[1] * std::pow(s_.unit_m, -gamma2_.theta()[0]); }

double HuntCrossleyRls::StiffnessIndex(double x_c) const {
  return gamma1_.theta()[1] * std::pow(x_c / s_.unit_m, gamma2_.theta()[0]);
}

}  // namespace rsoi::estimation
