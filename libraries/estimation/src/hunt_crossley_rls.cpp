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
  require(s.hold_on_unloading >= 0.0 && s.hold_on_unloading < 1.0, "hold_on_unloading: expected a fraction in [0, 1)");
  require(std::isfinite(s.a0) && std::isfinite(s.k) && std::isfinite(s.lambda), "initial: expected finite numbers");
  s_ = s;
  const double k_w = s.k * std::pow(s.unit_m, s.n);
  const double lambda_w = s.lambda * std::pow(s.unit_m, s.n + 1.0);
  // A zero prior covariance for a0 gives it zero gain: it stays at its initial value.
  Eigen::Vector3d p0_1 = s.p0_1;
  if (s.hold_a0) p0_1[0] = 0.0;
  gamma1_.Configure(s.beta1, Eigen::Vector3d(s.a0, k_w, lambda_w), p0_1);
  gamma1_.BoundCovariance(p0_1.sum());
  damping_ratio_ = s.k > 0.0 ? lambda_w / k_w : 0.0;
  gamma2_.Configure(s.beta2, Eigen::Matrix<double, 1, 1>(s.n), s.p0_2);
  at_session_n_ = gamma1_;
  session_n_ = s.n;
  session_count_ = 0;
  session_next_ = 0;
  gamma2_updates_ = 0;
  Reset();
}

double HuntCrossleyRls::n() const { return s_.session_n ? session_n_ : gamma2_.theta()[0]; }

void HuntCrossleyRls::EndPalpation() {
  const double n = gamma2_.theta()[0];
  if (!s_.session_n || gamma2_updates_ < kSessionMinUpdates || !std::isfinite(n)) return;
  session_[session_next_] = n;
  session_next_ = (session_next_ + 1) % kSessionCapacity;
  session_count_ = std::min(session_count_ + 1, kSessionCapacity);
  std::array<double, kSessionCapacity> sorted = session_;
  const auto end = sorted.begin() + session_count_;
  std::sort(sorted.begin(), end);
  const int m = session_count_ / 2;
  session_n_ = session_count_ % 2 == 1 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  // The fit at the session's n starts from the initial values at that n (k in working units
  // depends on it).
  const double k_w = s_.k * std::pow(s_.unit_m, session_n_);
  const double lambda_w = s_.lambda * std::pow(s_.unit_m, session_n_ + 1.0);
  at_session_n_.Configure(s_.beta1, Eigen::Vector3d(s_.a0, k_w, lambda_w), gamma1_.initial_covariance());
}

void HuntCrossleyRls::Reset() {
  EndPalpation();
  gamma2_updates_ = 0;
  deepest_ = 0.0;
  held_ = false;
  gamma1_.Reset();
  gamma2_.Reset();
  at_session_n_.Reset();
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
  const double k_session = std::pow(slope, session_n_);
  if (s_.session_n && k_session > 0.0 && std::isfinite(k_session)) {
    at_session_n_.Restart(Eigen::Vector3d(at_session_n_.initial()[0], k_session, damping_ratio_ * k_session));
  }
  ++skips_.warm_starts;
}

ModelUpdate HuntCrossleyRls::Update(const Indentation& s) {
  const Eigen::Vector3d published_before = published().theta();
  const double n_published = n();
  const Eigen::Vector3d theta1_before = gamma1_.theta();
  const double n_before = gamma2_.theta()[0];
  if (!held_) {
    UpdateOffset(s);
    const double depth = s.x / s_.unit_m + x0_;
    deepest_ = std::max(deepest_, depth);
    held_ = s_.hold_on_unloading > 0.0 && deepest_ > s_.min_log_depth_m / s_.unit_m &&
            depth < s_.hold_on_unloading * deepest_;
    if (held_) ++skips_.unloading_holds;
    if (!held_) return Fit(s, depth, published_before, n_published, theta1_before, n_before);
  }
  // Held: the estimate stands; the prediction follows the tool.
  const double x = std::max(s.x / s_.unit_m + x0_, 0.0);
  const Eigen::Vector3d& t = published_before;
  return {t[0] + (t[1] + t[2] * s.xdot / s_.unit_m) * std::pow(x, n_published), 0.0};
}

ModelUpdate HuntCrossleyRls::Fit(const Indentation& s, double x, const Eigen::Vector3d& published_before,
                                 double n_published, const Eigen::Vector3d& theta1_before, double n_before) {
  const double xdot = s.xdot / s_.unit_m;
  if (!(x > 0.0)) {
    ++skips_.not_indented;
    return {published_before[0], 0.0};
  }
  const double xn = std::pow(x, n_before);
  gamma1_.Update(Eigen::Vector3d(1.0, xn, xn * xdot), s.f);
  if (s_.session_n) {
    const double xs = std::pow(x, session_n_);
    at_session_n_.Update(Eigen::Vector3d(1.0, xs, xs * xdot), s.f);
  }
  const Eigen::Vector3d& t = gamma1_.theta();
  const double resistance = t[1] + t[2] * xdot;
  const double argument = resistance > 0.0 ? (s.f - t[0]) / resistance : -1.0;
  if (x > s_.min_log_depth_m / s_.unit_m && argument > 0.0) {
    gamma2_.Update(Eigen::Matrix<double, 1, 1>(std::log(x)), std::log(argument));
    ++gamma2_updates_;
    const double n = gamma2_.theta()[0];
    if (n < s_.n_min || n > s_.n_max) {
      gamma2_.Set(0, n < s_.n_min ? s_.n_min : s_.n_max);
      ++skips_.n_clamped;
    }
  } else {
    ++skips_.log_guard;
  }
  if (!s_.session_n) {
    const double n = gamma2_.theta()[0];
    const Eigen::Vector4d now(t[0], t[1], t[2], n);
    const Eigen::Vector4d before(theta1_before[0], theta1_before[1], theta1_before[2], n_before);
    return {t[0] + resistance * std::pow(x, n), RelativeIncrement(now, before)};
  }
  const Eigen::Vector3d& q = at_session_n_.theta();
  const Eigen::Vector4d now(q[0], q[1], q[2], session_n_);
  const Eigen::Vector4d before(published_before[0], published_before[1], published_before[2], n_published);
  return {q[0] + (q[1] + q[2] * xdot) * std::pow(x, session_n_), RelativeIncrement(now, before)};
}

void HuntCrossleyRls::Parameters(double* si) const {
  const Eigen::Vector3d& t = published().theta();
  const double n = this->n();
  si[0] = t[0];
  si[1] = t[1] * std::pow(s_.unit_m, -n);
  si[2] = t[2] * std::pow(s_.unit_m, -(n + 1.0));
  si[3] = n;
  si[4] = x0_ * s_.unit_m;
}

double HuntCrossleyRls::Stiffness() const { return published().theta()[1] * std::pow(s_.unit_m, -n()); }

double HuntCrossleyRls::StiffnessIndex(double x_c) const {
  return published().theta()[1] * std::pow(x_c / s_.unit_m, n());
}

}  // namespace rsoi::estimation
