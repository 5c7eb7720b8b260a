// rsoi-tissue-validate: offline validation of the seven tissue models (Yamamoto 2011, 2.3) on
// palpation trials, and the cutting of a testbed recording into trials.
//
//   rsoi-tissue-validate cut RECORDING_DIR --out TRIALS_DIR [--hard-center X,Y,Z --hard-radius R]
//   rsoi-tissue-validate fit TRIALS... [--out DIR] [--units cm|si] [--label soft|hard] ...
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>

#include <CLI/CLI.hpp>

#include "rsoi/tissue/validation.hpp"

namespace {

namespace fs = std::filesystem;
using namespace rsoi::tissue;

struct CutArgs {
  std::string recording;
  std::string out;
  std::vector<double> hard_center;
  double hard_radius = 0.0;
  std::vector<double> direction{0.0, 0.0, -1.0};
  std::size_t min_samples = 100;
  CutOptions files;
};

struct FitArgs {
  std::vector<std::string> inputs;
  std::string out;
  std::string units = "cm";
  std::string label;
  std::string soft_pattern = "soft";
  std::string hard_pattern = "hard|lump";
  double xc_mm = 3.0;
  std::vector<std::string> models;
  int max_iterations = 200;
  double tolerance = 1e-3;
};

int Cut(const CutArgs& a) {
  CutOptions o = a.files;
  o.direction = Eigen::Vector3d(a.direction[0], a.direction[1], a.direction[2]);
  if (o.direction.norm() <= 0.0) throw std::invalid_argument("--direction: expected a non-zero vector, got 0,0,0");
  o.direction.normalize();
  o.min_samples = a.min_samples;
  if (!a.hard_center.empty()) {
    o.hard_center = Eigen::Vector3d(a.hard_center[0], a.hard_center[1], a.hard_center[2]);
    o.hard_radius = a.hard_radius;
  }
  const CutResult cut = CutRecording(a.recording, o);
  fs::create_directories(a.out);
  int soft = 0, hard = 0;
  for (const Trial& t : cut.trials) {
    WriteTrialCsv(t, fs::path(a.out) / (t.name + ".csv"));
    soft += t.region == Region::kSoft ? 1 : 0;
    hard += t.region == Region::kHard ? 1 : 0;
  }
  for (const std::string& s : cut.skipped) std::cerr << "rsoi-tissue-validate: skipped " << s << "\n";
  std::cout << "wrote " << cut.trials.size() << " trials (" << soft << " soft, " << hard << " hard) to " << a.out
            << "\n";
  return cut.trials.empty() ? 1 : 0;
}

std::vector<fs::path> TrialFiles(const std::vector<std::string>& inputs) {
  std::vector<fs::path> files;
  for (const std::string& in : inputs) {
    if (fs::is_directory(in)) {
      std::vector<fs::path> here;
      for (const auto& e : fs::directory_iterator(in)) {
        if (e.is_regular_file() && e.path().extension() == ".csv") here.push_back(e.path());
      }
      std::sort(here.begin(), here.end());
      if (here.empty()) throw std::invalid_argument(in + ": no .csv trial files in this directory");
      files.insert(files.end(), here.begin(), here.end());
    } else if (fs::is_regular_file(in)) {
      files.emplace_back(in);
    } else {
      throw std::invalid_argument(in + ": no such file or directory");
    }
  }
  return files;
}

int FitAll(const FitArgs& a) {
  const Units units = a.units == "si" ? Units::kSI : Units::kDissertation;
  const std::regex soft(a.soft_pattern, std::regex::icase);
  const std::regex hard(a.hard_pattern, std::regex::icase);
  std::vector<Trial> trials;
  for (const fs::path& file : TrialFiles(a.inputs)) {
    Trial t = ReadTrialCsv(file);
    if (a.label == "soft" || a.label == "hard") {
      t.region = a.label == "soft" ? Region::kSoft : Region::kHard;
    } else if (t.region == Region::kUnknown) {
      const std::string name = file.filename().string();
      const bool is_soft = std::regex_search(name, soft);
      const bool is_hard = std::regex_search(name, hard);
      if (is_soft == is_hard) {
        throw std::invalid_argument(file.string() + ": no soft/hard label: no region column, and the file name " +
                                    (is_soft ? "matches both" : "matches neither") + " --soft-pattern \"" +
                                    a.soft_pattern + (is_soft ? "\" and" : "\" nor") + " --hard-pattern \"" +
                                    a.hard_pattern + "\" (or give --label soft|hard)");
      }
      t.region = is_hard ? Region::kHard : Region::kSoft;
    }
    trials.push_back(std::move(t));
  }
  ValidationOptions options;
  options.x_c = a.xc_mm * 1e-3;
  options.hunt_crossley.max_iterations = a.max_iterations;
  options.hunt_crossley.increment_tolerance = a.tolerance;
  if (!a.models.empty()) {
    options.models.clear();
    for (const std::string& m : a.models) options.models.push_back(ModelFromKey(m));
  }
  const ValidationReport report = Validate(trials, options);
  WriteMarkdown(report, std::cout, units);
  if (!a.out.empty()) {
    WriteCsv(report, a.out, units);
    std::ofstream md(fs::path(a.out) / "tables.md");
    WriteMarkdown(report, md, units);
    if (!md) throw std::runtime_error(a.out + "/tables.md: write failed");
  }
  for (const std::string& f : report.failures) std::cerr << "rsoi-tissue-validate: warning: " << f << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Offline validation of the seven tissue models (Yamamoto 2011, Table 2.1) on palpation trials"};
  app.require_subcommand(1);

  CutArgs cut;
  auto* cut_cmd = app.add_subcommand("cut", "Cut a testbed recording (csv_sink files) into one trial CSV per contact");
  cut_cmd->option_defaults()->always_capture_default();
  cut_cmd->add_option("recording", cut.recording, "Directory of the recording (rsoi run --out)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cut_cmd->add_option("--out", cut.out, "Directory for the trial CSVs")->required();
  cut_cmd->add_option("--hard-center", cut.hard_center, "X,Y,Z (m): centre of the hard region, robot frame")
      ->delimiter(',')
      ->expected(3);
  cut_cmd
      ->add_option("--hard-radius", cut.hard_radius,
                   "Radius (m) across the palpation axis: contacts within it are hard")
      ->check(CLI::NonNegativeNumber);
  cut_cmd->add_option("--direction", cut.direction, "X,Y,Z: palpation direction, into the tissue")
      ->delimiter(',')
      ->expected(3);
  cut_cmd->add_option("--min-samples", cut.min_samples, "Contacts with fewer samples are skipped");
  cut_cmd->add_option("--position-file", cut.files.position_file, "rsoi.msg.Pose CSV of the tool");
  cut_cmd->add_option("--velocity-file", cut.files.velocity_file, "rsoi.msg.Twist CSV of the tool");
  cut_cmd->add_option("--force-file", cut.files.force_file, "rsoi.msg.Wrench CSV of the force sensor");
  cut_cmd->add_option("--contact-file", cut.files.contact_file, "rsoi.msg.ContactEvent CSV (the force sensor's)");

  FitArgs fit;
  auto* fit_cmd = app.add_subcommand("fit", "Fit every model to every trial; print the validation tables");
  fit_cmd->option_defaults()->always_capture_default();
  fit_cmd->add_option("trials", fit.inputs, "Trial CSV files or directories of them")->required();
  fit_cmd->add_option("--out", fit.out, "Also write tables.md and CSV tables into this directory");
  fit_cmd->add_option("--units", fit.units, "Units of the printed parameters: cm (N, cm, s: the dissertation's) or si")
      ->check(CLI::IsMember({"cm", "si"}));
  fit_cmd->add_option("--label", fit.label, "Label every trial soft or hard (overrides region columns)")
      ->check(CLI::IsMember({"soft", "hard"}));
  fit_cmd->add_option("--soft-pattern", fit.soft_pattern,
                      "Regex on the file name for soft trials without a region column");
  fit_cmd->add_option("--hard-pattern", fit.hard_pattern,
                      "Regex on the file name for hard trials without a region column");
  fit_cmd->add_option("--xc-mm", fit.xc_mm, "Indentation depth x_c (mm) of the stiffness index K = k x_c^n")
      ->check(CLI::PositiveNumber);
  fit_cmd->add_option("--models", fit.models, "Models to fit (keys or numbers 1-7; default all)")->delimiter(',');
  fit_cmd->add_option("--max-iterations", fit.max_iterations, "Hunt-Crossley: Levenberg-Marquardt iteration limit")
      ->check(CLI::PositiveNumber);
  fit_cmd->add_option("--tolerance", fit.tolerance, "Hunt-Crossley: stop when ||delta theta|| (N, cm) is below this")
      ->check(CLI::PositiveNumber);

  CLI11_PARSE(app, argc, argv);
  try {
    if (*cut_cmd) return Cut(cut);
    return FitAll(fit);
  } catch (const std::exception& e) {
    std::cerr << "rsoi-tissue-validate: error: " << e.what() << "\n";
    return 1;
  }
}
