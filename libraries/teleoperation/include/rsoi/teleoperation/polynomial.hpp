#pragma once
/// @file
/// Real polynomials in the Laplace variable s and ratios of them: the few operations the
/// four-channel analysis needs (sum, product, evaluation at complex s), roots by the eigenvalues
/// of the companion matrix (Eigen), and the Routh-Hurwitz test.

#include <complex>
#include <initializer_list>

#include <Eigen/Core>

namespace rsoi::teleoperation {

/// p(s) = c[0] + c[1] s + ... + c[n] s^n. Leading coefficients that are zero relative to the
/// largest one (|c| <= 1e-12 max|c|) are dropped, so that cancellations such as M_m M_s -
/// (alpha M_m)(beta M_s) at alpha = beta = 1 lower the degree instead of leaving a 1e-20 term.
class Polynomial {
 public:
  Polynomial() : c_(Eigen::VectorXd::Zero(1)) {}
  /// Coefficients in ascending powers of s: {c0, c1, c2} is c0 + c1 s + c2 s^2.
  Polynomial(std::initializer_list<double> ascending);
  explicit Polynomial(Eigen::VectorXd ascending);
  /// A constant.
  static Polynomial Constant(double c) { return Polynomial({c}); }

  int degree() const { return static_cast<int>(c_.size()) - 1; }
  /// Coefficient of s^i (0 beyond the degree).
  double operator[](int i) const { return i >= 0 && i < c_.size() ? c_[i] : 0.0; }
  const Eigen::VectorXd& coefficients() const { return c_; }
  bool IsZero() const { return c_.size() == 1 && c_[0] == 0.0; }

  std::complex<double> operator()(std::complex<double> s) const;
  /// Roots by the eigenvalues of the companion matrix (empty for a constant).
  Eigen::VectorXcd Roots() const;

  friend Polynomial operator+(const Polynomial& a, const Polynomial& b);
  friend Polynomial operator-(const Polynomial& a, const Polynomial& b);
  friend Polynomial operator*(const Polynomial& a, const Polynomial& b);
  friend Polynomial operator*(double k, const Polynomial& a);
  friend Polynomial operator-(const Polynomial& a) { return -1.0 * a; }

 private:
  void Trim();
  Eigen::VectorXd c_;
};

/// The Routh-Hurwitz verdict on a polynomial: stable when every root has a negative real part.
struct RouthResult {
  bool stable = false;
  /// Sign changes in the first column = roots in the open right half-plane (when no zero
  /// appeared in the first column; a zero there means a root on or right of the imaginary axis).
  int sign_changes = 0;
  bool zero_in_first_column = false;
  Eigen::VectorXd first_column;  ///< from s^n down to s^0
};
/// The Routh table's first column. A degree-0 polynomial is stable (no roots) unless it is zero.
RouthResult RouthHurwitz(const Polynomial& p);

/// Largest real part of the roots (-infinity for a constant).
double LargestRealPart(const Polynomial& p);

/// num(s) / den(s).
struct Rational {
  Polynomial num;
  Polynomial den;
  std::complex<double> operator()(std::complex<double> s) const { return num(s) / den(s); }
  std::complex<double> AtFrequency(double omega_rad_s) const { return (*this)({0.0, omega_rad_s}); }
};

}  // namespace rsoi::teleoperation
