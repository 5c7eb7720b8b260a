#include <cmath>
#include <cstdio>
#include <fstream>

#include "rsoi/tissue/validation.hpp"

namespace rsoi::tissue {
namespace {

std::string F(const char* format, double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string Cell(const TableCell& c, bool std_dev) {
  if (c.sets == 0) return "-";
  return F("%.4f", std_dev ? c.std : c.mean);
}

void ErrorTable(const ValidationReport& report, const std::vector<std::array<TableCell, 2>>& table, std::ostream& out) {
  out << "| # | model | soft mean | soft std | hard mean | hard std | sets (soft/hard) |\n"
         "|---|---|---|---|---|---|---|\n";
  for (std::size_t m = 0; m < report.models.size(); ++m) {
    const ModelInfo& info = Info(report.models[m]);
    out << "| " << info.number << " | " << info.name << " | " << Cell(table[m][0], false) << " | "
        << Cell(table[m][0], true) << " | " << Cell(table[m][1], false) << " | " << Cell(table[m][1], true) << " | "
        << table[m][0].sets << "/" << table[m][1].sets;
    if (table[m][0].failed + table[m][1].failed > 0) {
      out << " (failed fits: " << table[m][0].failed + table[m][1].failed << ")";
    }
    out << " |\n";
  }
}

int Count(const ValidationReport& r, Region region) {
  int n = 0;
  for (const TrialResult& t : r.trials) n += t.region == region ? 1 : 0;
  return n;
}

std::ofstream Open(const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot open the file for writing");
  return out;
}

}  // namespace

Separation HuntCrossleySeparation(const ValidationReport& report, bool stiffness_index, Units units) {
  Separation s;
  std::size_t m = report.models.size();
  for (std::size_t i = 0; i < report.models.size(); ++i) {
    if (report.models[i] == ModelId::kHuntCrossley) m = i;
  }
  if (m == report.models.size()) return s;
  for (const TrialResult& t : report.trials) {
    const FitResult& fit = t.fits[m];
    if (!fit.ok()) continue;
    const double v = stiffness_index ? t.stiffness_index
                                     : ConvertParameters(ModelId::kHuntCrossley, fit.theta, Units::kSI, units)(1);
    const bool hard = t.region == Region::kHard;
    int& count = hard ? s.hard : s.soft;
    double& lo = hard ? s.hard_min : s.soft_min;
    double& hi = hard ? s.hard_max : s.soft_max;
    lo = count == 0 ? v : std::min(lo, v);
    hi = count == 0 ? v : std::max(hi, v);
    ++count;
  }
  return s;
}

void WriteMarkdown(const ValidationReport& report, std::ostream& out, Units units) {
  const int soft = Count(report, Region::kSoft);
  const int hard = Count(report, Region::kHard);
  out << "# Tissue model validation: " << report.trials.size() << " trials (" << soft << " soft, " << hard
      << " hard)\n\n";
  out << "## Self-validation\n\nMean and standard deviation of |f - f_hat| (N) over each trial, with the "
         "trial's own fit, averaged over the trials of each region.\n\n";
  ErrorTable(report, report.self, out);
  out << "\n## Cross-validation\n\nEach trial's parameters applied to every trial of its region (itself "
         "included: n trials give n^2 sets), |f - f_hat| (N) averaged over the sets.\n\n";
  ErrorTable(report, report.cross, out);

  const std::string length = units == Units::kSI ? "m" : "cm";
  out << "\n## Fitted parameters\n\nUnits: N, " << length << ", s"
      << (units == Units::kSI ? "" : " (the dissertation's)") << ". K = k x_c^n at x_c = " << F("%g", report.x_c * 1e3)
      << " mm (N).\n";
  for (std::size_t m = 0; m < report.models.size(); ++m) {
    const ModelId id = report.models[m];
    const ModelInfo& info = Info(id);
    out << "\n### Model " << info.number << ": " << info.name << ", " << info.equation << "\n\n| trial | region |";
    for (std::size_t p = 0; p < info.parameters.size(); ++p) {
      out << " " << info.parameters[p].name << " (" << ParameterUnit(id, p, units) << ") |";
    }
    if (id == ModelId::kHuntCrossley) out << " K (N) |";
    out << " rms residual (N) |\n|---|---|";
    for (std::size_t p = 0; p <= info.parameters.size() + (id == ModelId::kHuntCrossley ? 1 : 0); ++p) out << "---|";
    out << "\n";
    for (const TrialResult& t : report.trials) {
      const FitResult& fit = t.fits[m];
      out << "| " << t.name << " | " << ToString(t.region) << " |";
      if (!fit.ok()) {
        out << " " << ToString(fit.status) << " |\n";
        continue;
      }
      const Eigen::VectorXd theta = ConvertParameters(id, fit.theta, Units::kSI, units);
      for (Eigen::Index p = 0; p < theta.size(); ++p) out << " " << F("%.4g", theta(p)) << " |";
      if (id == ModelId::kHuntCrossley) out << " " << F("%.4g", t.stiffness_index) << " |";
      out << " " << F("%.4f", fit.rms_residual) << " |\n";
    }
  }

  out << "\n## Hunt-Crossley stiffness by region\n\n| quantity | soft min | soft max | hard min | hard max | "
         "separates soft from hard |\n|---|---|---|---|---|---|\n";
  for (const bool index : {false, true}) {
    const Separation s = HuntCrossleySeparation(report, index, units);
    out << "| " << (index ? "K (N)" : "k (" + ParameterUnit(ModelId::kHuntCrossley, 1, units) + ")") << " | "
        << F("%.4g", s.soft_min) << " | " << F("%.4g", s.soft_max) << " | " << F("%.4g", s.hard_min) << " | "
        << F("%.4g", s.hard_max) << " | " << (s.separated() ? "yes" : "no") << " |\n";
  }
  if (!report.failures.empty()) {
    out << "\n## Fits that failed (left out of the tables)\n\n";
    for (const std::string& f : report.failures) out << "- " << f << "\n";
  }
}

void WriteCsv(const ValidationReport& report, const std::filesystem::path& dir, Units units) {
  std::filesystem::create_directories(dir);
  for (const bool cross : {false, true}) {
    std::ofstream out = Open(dir / (cross ? "cross_validation.csv" : "self_validation.csv"));
    out << "model_number,model,region,mean_abs_error_n,std_abs_error_n,sets,failed_fits\n";
    const auto& table = cross ? report.cross : report.self;
    for (std::size_t m = 0; m < report.models.size(); ++m) {
      for (std::size_t r = 0; r < 2; ++r) {
        const TableCell& c = table[m][r];
        out << Info(report.models[m]).number << ',' << Info(report.models[m]).key << ',' << (r == 0 ? "soft" : "hard")
            << ',' << (c.sets ? F("%.6g", c.mean) : "") << ',' << (c.sets ? F("%.6g", c.std) : "") << ',' << c.sets
            << ',' << c.failed << '\n';
      }
    }
  }
  std::ofstream params = Open(dir / "parameters.csv");
  params << "trial,region,model_number,model,status,parameter,value,unit,value_si,unit_si\n";
  std::ofstream errors = Open(dir / "trial_errors.csv");
  errors << "trial,region,samples,model_number,model,status,self_mean_abs_error_n,self_std_abs_error_n,"
            "rms_residual_n,iterations,message\n";
  for (const TrialResult& t : report.trials) {
    for (std::size_t m = 0; m < report.models.size(); ++m) {
      const ModelId id = report.models[m];
      const ModelInfo& info = Info(id);
      const FitResult& fit = t.fits[m];
      std::string message = fit.message;
      for (char& c : message) c = c == ',' ? ';' : c;
      errors << t.name << ',' << ToString(t.region) << ',' << t.samples << ',' << info.number << ',' << info.key << ','
             << ToString(fit.status) << ',' << (fit.ok() ? F("%.6g", t.self[m].mean) : "") << ','
             << (fit.ok() ? F("%.6g", t.self[m].std) : "") << ',' << F("%.6g", fit.rms_residual) << ','
             << fit.iterations << ',' << message << '\n';
      if (!fit.ok()) continue;
      const Eigen::VectorXd theta = ConvertParameters(id, fit.theta, Units::kSI, units);
      for (std::size_t p = 0; p < info.parameters.size(); ++p) {
        const auto i = static_cast<Eigen::Index>(p);
        params << t.name << ',' << ToString(t.region) << ',' << info.number << ',' << info.key << ",ok,"
               << info.parameters[p].name << ',' << F("%.8g", theta(i)) << ',' << ParameterUnit(id, p, units) << ','
               << F("%.8g", fit.theta(i)) << ',' << ParameterUnit(id, p, Units::kSI) << '\n';
      }
      if (id == ModelId::kHuntCrossley) {
        params << t.name << ',' << ToString(t.region) << ',' << info.number << ',' << info.key << ",ok,K,"
               << F("%.8g", t.stiffness_index) << ",N," << F("%.8g", t.stiffness_index) << ",N\n";
      }
    }
  }
}

}  // namespace rsoi::tissue
