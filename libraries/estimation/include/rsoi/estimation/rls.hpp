#pragma once
/// @file
/// Recursive least squares with a forgetting factor (Yamamoto 2011, 2.5.1 and Appendix A.2.2):
///
///     L_n     = P_{n-1} phi_n / (beta + phi_n^T P_{n-1} phi_n)
///     theta_n = theta_{n-1} + L_n (y_n - phi_n^T theta_{n-1})
///     P_n     = (I - L_n phi_n^T) P_{n-1} / beta
///
/// optionally with trace(P) bounded against wind-up (BoundCovariance).
/// Fixed-size Eigen storage: an update never allocates.

#include <limits>

#include <Eigen/Core>

namespace rsoi::estimation {

template <int N>
class Rls {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;

  /// `beta` in (0, 1]; P0 = p0 I.
  void Configure(double beta, const Vector& theta0, double p0) { Configure(beta, theta0, Vector::Constant(p0)); }
  /// P0 = diag(p0): a small entry keeps that parameter near its initial value.
  void Configure(double beta, const Vector& theta0, const Vector& p0) {
    beta_ = beta;
    theta0_ = theta0;
    p0_ = p0;
    Reset();
  }
  void Reset() {
    theta_ = theta0_;
    p_ = p0_.asDiagonal();
  }
  /// One update; returns the a-priori error y - phi^T theta_{n-1}.
  double Update(const Vector& phi, double y) {
    const Vector p_phi = p_ * phi;
    const double denominator = beta_ + phi.dot(p_phi);
    const Vector gain = p_phi / denominator;
    const double error = y - phi.dot(theta_);
    theta_ += gain * error;
    p_ = (p_ - gain * p_phi.transpose()) / beta_;
    // Keep P symmetric against round-off, which otherwise grows under forgetting.
    p_ = 0.5 * (p_ + p_.transpose()).eval();
    // Bounded covariance (when asked): without excitation in some direction (the tool held still:
    // xdot ~ 0) forgetting grows P there by 1/beta per update without limit ("wind-up"), and
    // sensor noise then throws the estimate about. P is scaled back to the bound.
    const double trace = p_.trace();
    if (trace > max_trace_) p_ *= max_trace_ / trace;
    return error;
  }
  /// Bounds trace(P) (default: unbounded, as the dissertation's RLS).
  void BoundCovariance(double max_trace) { max_trace_ = max_trace; }
  /// Restarts from `theta` with P = P0 (a warm start).
  void Restart(const Vector& theta) {
    theta_ = theta;
    p_ = p0_.asDiagonal();
  }
  const Vector& initial() const { return theta0_; }
  const Vector& initial_covariance() const { return p0_; }
  /// Overwrites one parameter (the coupled Hunt-Crossley estimators clamp theirs).
  void Set(int i, double value) { theta_[i] = value; }

  const Vector& theta() const { return theta_; }
  const Matrix& covariance() const { return p_; }
  double beta() const { return beta_; }

 private:
  double beta_ = 0.98;
  Vector p0_ = Vector::Constant(100.0);
  double max_trace_ = std::numeric_limits<double>::infinity();
  Vector theta0_ = Vector::Zero();
  Vector theta_ = Vector::Zero();
  Matrix p_ = Matrix::Identity() * 100.0;
};

}  // namespace rsoi::estimation
