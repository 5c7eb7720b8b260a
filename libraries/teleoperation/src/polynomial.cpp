#include "rsoi/teleoperation/polynomial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace rsoi::teleoperation {

Polynomial::Polynomial(std::initializer_list<double> ascending) : c_(static_cast<Eigen::Index>(ascending.size())) {
  Eigen::Index i = 0;
  for (double c : ascending) c_[i++] = c;
  Trim();
}

Polynomial::Polynomial(Eigen::VectorXd ascending) : c_(std::move(ascending)) { Trim(); }

void Polynomial::Trim() {
  if (c_.size() == 0) {
    c_ = Eigen::VectorXd::Zero(1);
    return;
  }
  const double scale = c_.cwiseAbs().maxCoeff();
  Eigen::Index n = c_.size();
  while (n > 1 && std::abs(c_[n - 1]) <= 1e-12 * scale) --n;
  c_.conservativeResize(n);
  if (n == 1 && std::abs(c_[0]) <= 0.0) c_[0] = 0.0;
}

std::complex<double> Polynomial::operator()(std::complex<double> s) const {
  std::complex<double> v = 0.0;
  for (Eigen::Index i = c_.size() - 1; i >= 0; --i) v = v * s + c_[i];
  return v;
}

Eigen::VectorXcd Polynomial::Roots() const {
  const int n = degree();
  if (n < 1) return {};
  // Companion matrix of the monic polynomial: ones on the subdiagonal, -c_i / c_n in the last column.
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  companion.diagonal(-1).setOnes();
  companion.col(n - 1) = -c_.head(n) / c_[n];
  return Eigen::EigenSolver<Eigen::MatrixXd>(companion, false).eigenvalues();
}

Polynomial operator+(const Polynomial& a, const Polynomial& b) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(std::max(a.c_.size(), b.c_.size()));
  c.head(a.c_.size()) += a.c_;
  c.head(b.c_.size()) += b.c_;
  return Polynomial(std::move(c));
}

Polynomial operator-(const Polynomial& a, const Polynomial& b) { return a + (-1.0 * b); }

Polynomial operator*(const Polynomial& a, const Polynomial& b) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(a.c_.size() + b.c_.size() - 1);
  for (Eigen::Index i = 0; i < a.c_.size(); ++i) c.segment(i, b.c_.size()) += a.c_[i] * b.c_;
  return Polynomial(std::move(c));
}

Polynomial operator*(double k, const Polynomial& a) { return Polynomial(Eigen::VectorXd(k * a.c_)); }

RouthResult RouthHurwitz(const Polynomial& p) {
  RouthResult r;
  const int n = p.degree();
  if (n == 0) {
    r.stable = !p.IsZero();
    r.first_column = Eigen::VectorXd::Constant(1, p[0]);
    return r;
  }
  // Rows s^n and s^(n-1) from alternate coefficients (descending powers), then the usual recursion.
  const int width = n / 2 + 1;
  Eigen::MatrixXd table = Eigen::MatrixXd::Zero(n + 1, width + 1);
  for (int j = 0; j < width; ++j) {
    table(0, j) = p[n - 2 * j];
    table(1, j) = p[n - 1 - 2 * j];
  }
  const double scale = p.coefficients().cwiseAbs().maxCoeff();
  for (int i = 2; i <= n; ++i) {
    const double pivot = table(i - 1, 0);
    if (std::abs(pivot) <= 1e-14 * scale) break;  // zero in the first column: reported below
    for (int j = 0; j < width; ++j) {
      table(i, j) = (pivot * table(i - 2, j + 1) - table(i - 2, 0) * table(i - 1, j + 1)) / pivot;
    }
  }
  r.first_column = table.col(0);
  const double sign = r.first_column[0] > 0.0 ? 1.0 : -1.0;
  for (int i = 0; i <= n; ++i) {
    if (std::abs(r.first_column[i]) <= 1e-14 * scale) {
      r.zero_in_first_column = true;
      break;
    }
    if (i > 0 && (r.first_column[i] > 0.0) != (r.first_column[i - 1] > 0.0)) ++r.sign_changes;
  }
  r.stable = !r.zero_in_first_column && r.sign_changes == 0 && sign != 0.0;
  return r;
}

double LargestRealPart(const Polynomial& p) {
  const Eigen::VectorXcd roots = p.Roots();
  if (roots.size() == 0) return -std::numeric_limits<double>::infinity();
  return roots.real().maxCoeff();
}

}  // namespace rsoi::teleoperation
