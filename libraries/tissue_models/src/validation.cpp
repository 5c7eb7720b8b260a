#include "rsoi/tissue/validation.hpp"

#include <cmath>
#include <stdexcept>

namespace rsoi::tissue {
namespace {

/// A trial prepared for evaluating many parameter vectors: per linear model the SI regressor
/// matrix, for Hunt-Crossley the velocity and log-indentation.
class Predictor {
 public:
  Predictor(const Trial& trial, std::span<const ModelId> models) {
    const auto n = static_cast<Eigen::Index>(trial.samples.size());
    f_.resize(n);
    v_.resize(n);
    log_x_.resize(n);
    positive_.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Sample& s = trial.samples[static_cast<std::size_t>(i)];
      f_(i) = s.f;
      v_(i) = s.xdot;
      positive_(i) = s.x > 0.0;
      log_x_(i) = positive_(i) ? std::log(s.x) : 0.0;
    }
    for (const ModelId m : models) {
      Eigen::MatrixXd& x = regressors_[static_cast<std::size_t>(m) - 1];
      if (!Info(m).linear) continue;
      x.resize(n, static_cast<Eigen::Index>(Info(m).parameters.size()));
      Eigen::VectorXd phi(x.cols());
      for (Eigen::Index i = 0; i < n; ++i) {
        Regressors(m, trial.samples[static_cast<std::size_t>(i)], Units::kSI, phi);
        x.row(i) = phi.transpose();
      }
    }
  }

  ErrorStats Errors(ModelId model, const Eigen::VectorXd& theta) const {
    Eigen::ArrayXd e;
    if (model == ModelId::kHuntCrossley) {
      const Eigen::ArrayXd xn = positive_.select((theta(3) * log_x_.array()).exp(), 0.0);
      e = (f_.array() - theta(0) - (theta(1) + theta(2) * v_.array()) * xn).abs();
    } else {
      e = (f_ - regressors_[static_cast<std::size_t>(model) - 1] * theta).array().abs();
    }
    ErrorStats s;
    s.mean = e.mean();
    s.std = std::sqrt((e - s.mean).square().mean());
    return s;
  }

 private:
  Eigen::VectorXd f_, v_, log_x_;
  Eigen::Array<bool, Eigen::Dynamic, 1> positive_;
  std::array<Eigen::MatrixXd, 7> regressors_;
};

int RegionIndex(Region r) { return r == Region::kHard ? 1 : 0; }

void Add(TableCell& cell, const ErrorStats& e) {
  cell.mean += e.mean;
  cell.std += e.std;
  ++cell.sets;
}

void Finish(TableCell& cell) {
  if (cell.sets == 0) return;
  cell.mean /= cell.sets;
  cell.std /= cell.sets;
}

}  // namespace

ValidationReport Validate(std::span<const Trial> trials, const ValidationOptions& options) {
  ValidationReport report;
  report.models = options.models;
  report.x_c = options.x_c;
  const std::size_t nm = options.models.size();
  report.self.resize(nm);
  report.cross.resize(nm);
  std::vector<Predictor> predictors;
  predictors.reserve(trials.size());
  for (const Trial& trial : trials) {
    if (trial.region == Region::kUnknown) {
      throw std::invalid_argument("trial \"" + trial.name +
                                  "\" has no soft/hard label (a region column, a file-name pattern or an option)");
    }
    predictors.emplace_back(trial, options.models);
    TrialResult tr;
    tr.name = trial.name;
    tr.region = trial.region;
    tr.samples = trial.samples.size();
    for (std::size_t m = 0; m < nm; ++m) {
      const ModelId model = options.models[m];
      FitResult fit = Fit(model, trial.samples, options.hunt_crossley);
      ErrorStats self;
      TableCell& cell = report.self[m][static_cast<std::size_t>(RegionIndex(trial.region))];
      if (fit.ok()) {
        self = predictors.back().Errors(model, fit.theta);
        Add(cell, self);
        if (model == ModelId::kHuntCrossley) tr.stiffness_index = StiffnessIndex(fit.theta, options.x_c);
      } else {
        ++cell.failed;
        report.failures.push_back(trial.name + ": " + fit.message);
      }
      tr.fits.push_back(std::move(fit));
      tr.self.push_back(self);
    }
    report.trials.push_back(std::move(tr));
  }
  for (std::size_t m = 0; m < nm; ++m) {
    for (std::size_t i = 0; i < trials.size(); ++i) {
      const FitResult& fit = report.trials[i].fits[m];
      if (!fit.ok()) continue;
      TableCell& cell = report.cross[m][static_cast<std::size_t>(RegionIndex(trials[i].region))];
      for (std::size_t j = 0; j < trials.size(); ++j) {
        if (trials[j].region != trials[i].region) continue;
        Add(cell, predictors[j].Errors(report.models[m], fit.theta));
      }
    }
    for (std::size_t r = 0; r < 2; ++r) {
      report.cross[m][r].failed = report.self[m][r].failed;
      Finish(report.self[m][r]);
      Finish(report.cross[m][r]);
    }
  }
  return report;
}

}  // namespace rsoi::tissue
