#include "rsoi/tissue/fit.hpp"

#include <cmath>
#include <limits>

#include <Eigen/QR>

namespace rsoi::tissue {
namespace {

constexpr double kCm = 0.01;  // metres per centimetre: the fits' internal length unit
constexpr double kRankThreshold = 1e-10;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

FitResult Failure(ModelId model, FitStatus status, std::string message) {
  FitResult r;
  r.model = model;
  r.status = status;
  r.message = std::string(Info(model).key) + ": " + std::move(message);
  return r;
}

/// Degenerate-data checks shared by every model; empty when the samples are usable.
std::optional<FitResult> CheckSamples(ModelId model, std::span<const Sample> samples) {
  const std::size_t p = Info(model).parameters.size();
  if (samples.size() <= p) {
    return Failure(model, FitStatus::kDegenerate,
                   "degenerate data: " + std::to_string(samples.size()) + " samples for " + std::to_string(p) +
                       " parameters (need more samples than parameters)");
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    if (!std::isfinite(s.x) || !std::isfinite(s.xdot) || !std::isfinite(s.xddot) || !std::isfinite(s.f)) {
      return Failure(model, FitStatus::kDegenerate, "degenerate data: sample " + std::to_string(i) + " is not finite");
    }
  }
  return std::nullopt;
}

/// Least squares min ||X theta - y|| by column-pivoting QR of X with unit-norm columns.
/// Returns false when X is rank deficient (rank in *rank).
bool SolveScaled(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, Eigen::VectorXd* theta, Eigen::Index* rank) {
  const Eigen::VectorXd norms = x.colwise().norm().transpose();
  if ((norms.array() <= 0.0).any() || !norms.allFinite()) {
    *rank = (norms.array() > 0.0).count();
    return false;
  }
  const Eigen::MatrixXd scaled = x * norms.cwiseInverse().asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(scaled);
  qr.setThreshold(kRankThreshold);
  *rank = qr.rank();
  if (qr.rank() < x.cols()) return false;
  *theta = qr.solve(y).cwiseQuotient(norms);
  return true;
}

/// sqrt(diag(s^2 (X^T X)^-1)) from the column-pivoting QR of the column-scaled X; empty when X is
/// rank deficient.
Eigen::VectorXd StandardErrors(const Eigen::MatrixXd& x, double sigma2) {
  const Eigen::VectorXd norms = x.colwise().norm().transpose();
  if ((norms.array() <= 0.0).any()) return {};
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(x * norms.cwiseInverse().asDiagonal());
  qr.setThreshold(kRankThreshold);
  if (qr.rank() < x.cols()) return {};
  const Eigen::Index p = x.cols();
  const Eigen::MatrixXd r = qr.matrixR().topLeftCorner(p, p).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd r_inv = r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::MatrixXd cov = qr.colsPermutation() * (r_inv * r_inv.transpose()) * qr.colsPermutation().transpose();
  return (sigma2 * cov.diagonal()).cwiseSqrt().cwiseQuotient(norms);
}

/// Factors that take a parameter (or its standard error) from centimetres to SI.
Eigen::VectorXd ToSiFactors(ModelId model, double n) {
  Eigen::VectorXd ones = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(Info(model).parameters.size()));
  if (model == ModelId::kHuntCrossley) ones(3) = n;
  Eigen::VectorXd f = ConvertParameters(model, ones, Units::kDissertation, Units::kSI);
  if (model == ModelId::kHuntCrossley) f(3) = 1.0;
  return f;
}

double Sigma2(const Eigen::VectorXd& residual, Eigen::Index p) {
  return residual.squaredNorm() / static_cast<double>(residual.size() - p);
}

double Rms(const Eigen::VectorXd& r) { return std::sqrt(r.squaredNorm() / static_cast<double>(r.size())); }

/// Hunt-Crossley data in centimetres: x, xdot, f, x^n-safe logs.
struct HcData {
  Eigen::VectorXd x, v, f, log_x;
  Eigen::Array<bool, Eigen::Dynamic, 1> positive;

  explicit HcData(std::span<const Sample> samples) {
    const auto n = static_cast<Eigen::Index>(samples.size());
    x.resize(n), v.resize(n), f.resize(n), log_x.resize(n), positive.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Sample& s = samples[static_cast<std::size_t>(i)];
      x(i) = s.x / kCm;
      v(i) = s.xdot / kCm;
      f(i) = s.f;
      positive(i) = x(i) > 0.0;
      log_x(i) = positive(i) ? std::log(x(i)) : 0.0;
    }
  }
  /// x^n, 0 where x <= 0.
  Eigen::VectorXd Pow(double n) const { return positive.select((n * log_x.array()).exp(), 0.0).matrix(); }
  /// Residual f - g(theta) and, when `jacobian` is set, dg/dtheta.
  Eigen::VectorXd Residual(const Eigen::Vector4d& t, Eigen::MatrixXd* jacobian) const {
    const Eigen::VectorXd xn = Pow(t(3));
    const Eigen::ArrayXd elastic = t(1) + t(2) * v.array();
    if (jacobian != nullptr) {
      jacobian->resize(x.size(), 4);
      jacobian->col(0).setOnes();
      jacobian->col(1) = xn;
      jacobian->col(2) = xn.cwiseProduct(v);
      jacobian->col(3) = (elastic * xn.array() * log_x.array()).matrix();
    }
    return f - (t(0) + elastic * xn.array()).matrix();
  }
};

/// The best start over a grid of n, each solved linearly in (a0, k, lambda); false if none.
bool GridStart(const HcData& d, Eigen::Vector4d* start) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 20; ++i) {
    const double n = 1.0 + 0.1 * i;
    Eigen::MatrixXd x(d.x.size(), 3);
    x.col(0).setOnes();
    x.col(1) = d.Pow(n);
    x.col(2) = x.col(1).cwiseProduct(d.v);
    Eigen::VectorXd theta;
    Eigen::Index rank = 0;
    if (!SolveScaled(x, d.f, &theta, &rank)) continue;
    const double sse = (x * theta - d.f).squaredNorm();
    if (sse < best) {
      best = sse;
      *start << theta(0), theta(1), theta(2), n;
    }
  }
  return std::isfinite(best);
}

}  // namespace

std::string_view ToString(FitStatus status) {
  switch (status) {
    case FitStatus::kOk:
      return "ok";
    case FitStatus::kNotConverged:
      return "not_converged";
    case FitStatus::kDegenerate:
      return "degenerate";
  }
  return "?";
}

FitResult FitLinear(ModelId model, std::span<const Sample> samples) {
  const ModelInfo& info = Info(model);
  if (!info.linear) return Failure(model, FitStatus::kDegenerate, "not a linear model");
  if (auto bad = CheckSamples(model, samples)) return *bad;
  const auto p = static_cast<Eigen::Index>(info.parameters.size());
  const auto n = static_cast<Eigen::Index>(samples.size());
  Eigen::MatrixXd x(n, p);
  Eigen::VectorXd y(n);
  Eigen::VectorXd phi(p);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Sample& s = samples[static_cast<std::size_t>(i)];
    Regressors(model, s, Units::kDissertation, phi);
    x.row(i) = phi.transpose();
    y(i) = s.f;
  }
  Eigen::VectorXd theta;
  Eigen::Index rank = 0;
  if (!SolveScaled(x, y, &theta, &rank)) {
    return Failure(model, FitStatus::kDegenerate,
                   "degenerate data: the regressors are linearly dependent (rank " + std::to_string(rank) + " of " +
                       std::to_string(p) + "); the palpation needs varying indentation (and velocity, acceleration)");
  }
  FitResult r;
  r.model = model;
  r.status = FitStatus::kOk;
  const Eigen::VectorXd residual = y - x * theta;
  r.rms_residual = Rms(residual);
  r.theta = ConvertParameters(model, theta, Units::kDissertation, Units::kSI);
  r.standard_error = StandardErrors(x, Sigma2(residual, p)).cwiseProduct(ToSiFactors(model, 0.0));
  return r;
}

FitResult FitHuntCrossley(std::span<const Sample> samples, const HuntCrossleyOptions& options) {
  constexpr ModelId kModel = ModelId::kHuntCrossley;
  if (auto bad = CheckSamples(kModel, samples)) return *bad;
  const HcData d(samples);
  if (d.positive.count() < 4) {
    return Failure(kModel, FitStatus::kDegenerate,
                   "degenerate data: " + std::to_string(d.positive.count()) +
                       " samples with x > 0 (need at least 4 to identify k, lambda and n)");
  }
  Eigen::Vector4d theta;
  if (options.initial) {
    theta = ConvertParameters(kModel, *options.initial, Units::kSI, Units::kDissertation);
    if (!theta.allFinite()) return Failure(kModel, FitStatus::kDegenerate, "the initial parameters are not finite");
  } else if (!GridStart(d, &theta)) {
    return Failure(kModel, FitStatus::kDegenerate,
                   "degenerate data: no n in [1, 3] gives an identifiable linear problem in (a0, k, lambda)");
  }

  Eigen::MatrixXd jacobian;
  Eigen::VectorXd residual = d.Residual(theta, &jacobian);
  double cost = residual.squaredNorm();
  double mu = options.initial_damping;
  FitResult r;
  r.model = kModel;
  r.status = FitStatus::kNotConverged;
  const Eigen::Index rows = jacobian.rows();
  Eigen::MatrixXd augmented(rows + 4, 4);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(rows + 4);
  for (r.iterations = 1; r.iterations <= options.max_iterations; ++r.iterations) {
    // Marquardt: min ||J delta - r||^2 + mu ||D delta||^2 with D = diag(column norms of J),
    // solved as one augmented least-squares problem by QR.
    const Eigen::VectorXd scale = jacobian.colwise().norm().transpose().cwiseMax(1e-12);
    augmented.topRows(rows) = jacobian;
    augmented.bottomRows(4) = (std::sqrt(mu) * scale).asDiagonal();
    rhs.head(rows) = residual;
    const Eigen::Vector4d delta = augmented.householderQr().solve(rhs);
    const Eigen::Vector4d candidate = theta + delta;
    const Eigen::VectorXd candidate_residual = d.Residual(candidate, nullptr);
    const double candidate_cost = candidate_residual.squaredNorm();
    if (std::isfinite(candidate_cost) && candidate_cost < cost) {
      theta = candidate;
      cost = candidate_cost;
      residual = d.Residual(theta, &jacobian);
      mu = std::max(mu / 3.0, 1e-12);
      r.increment_norm = delta.norm();
      if (r.increment_norm < options.increment_tolerance) {
        r.status = FitStatus::kOk;
        break;
      }
    } else {
      mu *= 4.0;
      if (mu > 1e12) {
        r.message = "hunt_crossley: did not converge: no step reduces the residual (damping reached 1e12) after " +
                    std::to_string(r.iterations) + " iterations; last accepted increment norm " +
                    Num(r.increment_norm) + " >= " + Num(options.increment_tolerance);
        break;
      }
    }
  }
  if (r.status == FitStatus::kNotConverged && r.message.empty()) {
    r.iterations = options.max_iterations;
    r.message = "hunt_crossley: did not converge in " + std::to_string(options.max_iterations) +
                " iterations: last accepted increment norm " + Num(r.increment_norm) +
                " >= " + Num(options.increment_tolerance);
  }
  r.theta = ConvertParameters(kModel, theta, Units::kDissertation, Units::kSI);
  r.rms_residual = Rms(residual);
  if (r.status == FitStatus::kOk) {
    Eigen::VectorXd unused;
    Eigen::Index rank = 0;
    if (!SolveScaled(jacobian, residual, &unused, &rank)) {
      r.status = FitStatus::kDegenerate;
      r.message = "hunt_crossley: degenerate data: the parameters are not identifiable (Jacobian rank " +
                  std::to_string(rank) + " of 4 at the solution); the palpation needs varying indentation and velocity";
    } else {
      r.standard_error = StandardErrors(jacobian, Sigma2(residual, 4)).cwiseProduct(ToSiFactors(kModel, theta(3)));
    }
  }
  return r;
}

FitResult Fit(ModelId model, std::span<const Sample> samples, const HuntCrossleyOptions& options) {
  return model == ModelId::kHuntCrossley ? FitHuntCrossley(samples, options) : FitLinear(model, samples);
}

}  // namespace rsoi::tissue
