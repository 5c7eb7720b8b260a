#pragma once
/// @file
/// Batch identification of the tissue models (Yamamoto 2011, 2.3): linear least squares for
/// models 1-6 and Levenberg-Marquardt (damped Gauss-Newton) for Hunt-Crossley.
///
/// Every fit works internally in the dissertation's units (N, cm, s), where the parameters are
/// of order one, and returns SI. The linear fits solve min ||X theta - f|| with a column-pivoting
/// Householder QR of the column-equilibrated regressor matrix (never the normal equations), and
/// report a rank-deficient X as degenerate data. Hunt-Crossley stops, as in the dissertation,
/// when the norm of an accepted parameter increment (a0 in N, k in N/cm^n, lambda in
/// N s/cm^(n+1), n) falls below `increment_tolerance` (0.001).

#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>

#include "rsoi/tissue/models.hpp"

namespace rsoi::tissue {

enum class FitStatus {
  kOk,            ///< converged (linear fits always, if the data are not degenerate)
  kNotConverged,  ///< Hunt-Crossley: iteration limit reached or no step reduces the residual
  kDegenerate,    ///< too few samples, a non-finite sample, or parameters not identifiable
};

std::string_view ToString(FitStatus status);

struct FitResult {
  ModelId model = ModelId::kKelvinVoigt;
  FitStatus status = FitStatus::kDegenerate;
  std::string message;          ///< why, when not kOk
  Eigen::VectorXd theta;        ///< SI; kOk: the estimate; kNotConverged: the last iterate; kDegenerate: empty
  int iterations = 0;           ///< Levenberg-Marquardt iterations (accepted and rejected steps); 0 for linear fits
  double increment_norm = 0.0;  ///< norm of the last accepted increment, dissertation units (Hunt-Crossley)
  double rms_residual = 0.0;    ///< sqrt(mean((f - f_hat)^2)), N
  /// kOk: 1-sigma standard errors of theta (SI), from s^2 (X^T X)^-1 with s^2 = SSE / (N - p)
  /// (for Hunt-Crossley X is the Jacobian at the solution: the linearised covariance).
  Eigen::VectorXd standard_error;
  [[nodiscard]] bool ok() const { return status == FitStatus::kOk; }
};

struct HuntCrossleyOptions {
  /// Start (a0, k, lambda, n) in SI. Default: for n = 1.0, 1.1, ..., 3.0 solve the linear problem
  /// in (a0, k, lambda) and start from the best; this avoids the local minima the dissertation
  /// met from a zero start.
  std::optional<Eigen::Vector4d> initial;
  double increment_tolerance = 1e-3;  ///< on ||delta theta|| in N, cm units (the dissertation's 0.001)
  int max_iterations = 200;
  double initial_damping = 1e-3;  ///< Marquardt's mu, relative to diag(J^T J)
};

/// Least-squares fit of a linear model (1-6) to the samples.
[[nodiscard]] FitResult FitLinear(ModelId model, std::span<const Sample> samples);

/// Levenberg-Marquardt fit of Hunt-Crossley, f = a0 + (k + lambda xdot) x^n, with x^n = 0 for
/// x <= 0 (those samples then constrain a0 only).
[[nodiscard]] FitResult FitHuntCrossley(std::span<const Sample> samples, const HuntCrossleyOptions& options = {});

/// FitLinear or FitHuntCrossley by model.
[[nodiscard]] FitResult Fit(ModelId model, std::span<const Sample> samples, const HuntCrossleyOptions& options = {});

}  // namespace rsoi::tissue
