#pragma once
/// @file
/// Offline model validation (Yamamoto 2011, 2.3): every model fitted to every trial;
/// self-validation (each trial's own fit on that trial) and cross-validation (each trial's
/// parameters applied to every trial of the same region, itself included: n trials give n and
/// n^2 error sets). Each error set is the mean and the standard deviation of |f - f_hat| over a
/// trial's samples; a table cell averages them over the sets, per model and region (soft, hard),
/// as Tables 2.2, 2.4 and 2.5 do.

#include <array>
#include <filesystem>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "rsoi/tissue/fit.hpp"
#include "rsoi/tissue/trial.hpp"

namespace rsoi::tissue {

struct ValidationOptions {
  std::vector<ModelId> models{kAllModels.begin(), kAllModels.end()};
  HuntCrossleyOptions hunt_crossley;
  double x_c = 0.003;  ///< m: depth of the stiffness index K = k x_c^n (2.3.2)
};

/// Mean and (population) standard deviation of |f - f_hat| over one trial, N.
struct ErrorStats {
  double mean = 0.0;
  double std = 0.0;
};

/// One table cell: ErrorStats averaged over `sets` error sets; `failed` fits left out.
struct TableCell {
  double mean = 0.0;
  double std = 0.0;
  int sets = 0;
  int failed = 0;  ///< trials whose fit of this model failed (their parameters are not applied)
};

struct TrialResult {
  std::string name;
  Region region = Region::kUnknown;
  std::size_t samples = 0;
  std::vector<FitResult> fits;   ///< per ValidationReport::models
  std::vector<ErrorStats> self;  ///< per model; zero when the fit failed
  double stiffness_index = 0.0;  ///< K of the Hunt-Crossley fit (N), 0 when not fitted
};

struct ValidationReport {
  std::vector<ModelId> models;
  double x_c = 0.0;
  std::vector<TrialResult> trials;
  std::vector<std::array<TableCell, 2>> self;   ///< [model][0 soft, 1 hard]
  std::vector<std::array<TableCell, 2>> cross;  ///< [model][0 soft, 1 hard]
  std::vector<std::string> failures;            ///< one line per failed fit
};

/// The range of a Hunt-Crossley quantity over the trials of each region that fitted.
struct Separation {
  double soft_min = 0.0, soft_max = 0.0, hard_min = 0.0, hard_max = 0.0;
  int soft = 0, hard = 0;  ///< trials counted
  /// Both regions present and their ranges disjoint (every hard value above every soft one, or below).
  [[nodiscard]] bool separated() const { return soft > 0 && hard > 0 && (soft_max < hard_min || hard_max < soft_min); }
};
/// Hunt-Crossley's k (in `units`) when `stiffness_index` is false, else K = k x_c^n (N).
Separation HuntCrossleySeparation(const ValidationReport& report, bool stiffness_index, Units units);

/// Fit and validate. Every trial must be labelled soft or hard (std::invalid_argument otherwise).
ValidationReport Validate(std::span<const Trial> trials, const ValidationOptions& options = {});

/// The tables as Markdown: self- and cross-validation, the fitted parameters of every model per
/// trial in `units`, K = k x_c^n, and how Hunt-Crossley's k and K separate the regions.
void WriteMarkdown(const ValidationReport& report, std::ostream& out, Units units);

/// self_validation.csv, cross_validation.csv, parameters.csv, trial_errors.csv in `dir`.
void WriteCsv(const ValidationReport& report, const std::filesystem::path& dir, Units units);

}  // namespace rsoi::tissue
