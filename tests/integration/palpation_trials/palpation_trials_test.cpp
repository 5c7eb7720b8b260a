// manifests/palpation_trials.json run by rsoi (12 palpations through teleoperation, 6 over the
// hidden lump, 6 over soft tissue), cut into trials and validated by rsoi-tissue-validate: the
// dissertation's finding (2.3) on our phantom — Hunt-Crossley best or near-best in self- and
// cross-validation, and its k separating the lump from soft tissue. The tables are printed next
// to the dissertation's Table 2.2 (artificial heart tissue) and Table 2.3, and written with a
// force-indentation figure to this test's build directory.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rsoi/tissue/fit.hpp"
#include "rsoi/tissue/trial.hpp"

namespace rsoi::tissue {
namespace {

namespace fs = std::filesystem;

std::string Shell(const std::string& command, int* code) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

/// Rows of a CSV written by rsoi-tissue-validate, by column name.
std::vector<std::map<std::string, std::string>> ReadTable(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string cell;
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    return out;
  };
  if (std::getline(in, line)) header = split(line);
  while (std::getline(in, line)) {
    const auto cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

/// Mean |f - f_hat| per model (1..7) and region of a validation table.
using Means = std::map<int, std::map<std::string, double>>;
Means MeanErrors(const fs::path& file) {
  Means m;
  for (const auto& row : ReadTable(file)) {
    m[std::stoi(row.at("model_number"))][row.at("region")] = std::stod(row.at("mean_abs_error_n"));
  }
  return m;
}

// The dissertation's Table 2.2 (artificial heart tissue; models 1..7), N. The extracted text
// lists the rows from model 7 up; restored to model order here.
constexpr std::array<double, 7> kSelfSoft = {0.149, 0.135, 0.095, 0.091, 0.090, 0.074, 0.078};
constexpr std::array<double, 7> kSelfHard = {0.478, 0.445, 0.291, 0.256, 0.232, 0.234, 0.245};
constexpr std::array<double, 7> kCrossSoft = {0.375, 0.364, 0.369, 0.392, 0.406, 0.391, 0.369};
constexpr std::array<double, 7> kCrossHard = {0.645, 0.637, 0.439, 0.448, 0.514, 0.464, 0.431};
// Table 2.3, Hunt-Crossley k (N/cm^n) of the five soft and five calcified-artery trials.
constexpr std::array<double, 5> kKSoft = {5.518, 5.544, 5.741, 4.960, 5.984};
constexpr std::array<double, 5> kKHard = {8.687, 8.490, 10.412, 9.960, 10.293};

class PalpationTrials : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(::testing::TempDir()) / ("rsoi_palpation_trials_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    log_ = Shell(std::string(RSOI_BINARY) + " run manifests/palpation_trials.json --quiet --out " + dir_.string(),
                 &run_code_);
    if (run_code_ != 0) return;
    log_ += Shell(std::string(RSOI_TISSUE_VALIDATE) + " cut " + dir_.string() + " --out " + (dir_ / "trials").string() +
                      " --hard-center 0.035,0,0 --hard-radius 0.006",
                  &cut_code_);
    if (cut_code_ != 0) return;
    tables_ = Shell(std::string(RSOI_TISSUE_VALIDATE) + " fit " + (dir_ / "trials").string() + " --out " +
                        (dir_ / "tables").string(),
                    &fit_code_);
    std::ofstream(fs::path(RSOI_FIGURE_DIR) / "validation_tables.md") << tables_;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void SetUp() override {
    ASSERT_EQ(run_code_, 0) << log_;
    ASSERT_EQ(cut_code_, 0) << log_;
    ASSERT_EQ(fit_code_, 0) << tables_;
  }
  static fs::path dir_;
  static std::string log_, tables_;
  static int run_code_, cut_code_, fit_code_;
};
fs::path PalpationTrials::dir_;
std::string PalpationTrials::log_, PalpationTrials::tables_;
int PalpationTrials::run_code_ = -1, PalpationTrials::cut_code_ = -1, PalpationTrials::fit_code_ = -1;

TEST_F(PalpationTrials, CutsOneTrialPerPalpationLabelledByTheLump) {
  int soft = 0, hard = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "trials")) {
    const Trial t = ReadTrialCsv(e.path());
    soft += t.region == Region::kSoft ? 1 : 0;
    hard += t.region == Region::kHard ? 1 : 0;
    ASSERT_TRUE(t.contact);
    EXPECT_EQ(t.region == Region::kHard, t.contact->x() > 0) << e.path() << ": the lump is under the right hill";
    EXPECT_GT(t.samples.size(), 1000u) << e.path() << ": indent, hold and lift take over a second";
    const auto deepest = std::max_element(t.samples.begin(), t.samples.end(),
                                          [](const Sample& a, const Sample& b) { return a.x < b.x; });
    EXPECT_GT(deepest->x, 0.003) << e.path();
    EXPECT_LT(deepest->x, 0.007) << e.path();
  }
  EXPECT_EQ(soft, 6);
  EXPECT_EQ(hard, 6);
  std::printf("%s\n", log_.c_str());
}

TEST_F(PalpationTrials, HuntCrossleyIsBestOrNearBestInSelfAndCrossValidation) {
  const Means self = MeanErrors(dir_ / "tables" / "self_validation.csv");
  const Means cross = MeanErrors(dir_ / "tables" / "cross_validation.csv");
  std::printf("%s\n", tables_.c_str());
  std::printf(
      "Mean |f - f_hat| (N), ours (simulated prostate phantom) vs the dissertation's Table 2.2 "
      "(artificial heart tissue):\n\n| # | self soft | (2.2) | self hard | (2.2) | cross soft | (2.2) | "
      "cross hard | (2.2) |\n|---|---|---|---|---|---|---|---|---|\n");
  for (int m = 1; m <= 7; ++m) {
    const auto i = static_cast<std::size_t>(m - 1);
    std::printf("| %d | %.4f | %.3f | %.4f | %.3f | %.4f | %.3f | %.4f | %.3f |\n", m, self.at(m).at("soft"),
                kSelfSoft[i], self.at(m).at("hard"), kSelfHard[i], cross.at(m).at("soft"), kCrossSoft[i],
                cross.at(m).at("hard"), kCrossHard[i]);
  }
  // Near-best: within 10 % of the best model's error; and better than Kelvin-Voigt and
  // mass-damper-spring (models 1, 2), which the dissertation found inferior in both.
  for (const Means* table : {&self, &cross}) {
    for (const char* region : {"soft", "hard"}) {
      double best = 1e9;
      for (int m = 1; m <= 7; ++m) best = std::min(best, table->at(m).at(region));
      const double hc = table->at(7).at(region);
      const char* which = table == &self ? "self-validation" : "cross-validation";
      EXPECT_LE(hc, 1.10 * best) << which << ", " << region;
      EXPECT_LT(hc, table->at(1).at(region)) << which << ", " << region;
      EXPECT_LT(hc, table->at(2).at(region)) << which << ", " << region;
    }
  }
}

TEST_F(PalpationTrials, HuntCrossleyStiffnessSeparatesTheLumpFromSoftTissue) {
  std::map<std::string, std::vector<double>> k, big_k, n;
  for (const auto& row : ReadTable(dir_ / "tables" / "parameters.csv")) {
    if (row.at("model_number") != "7") continue;
    const double v = std::stod(row.at("value"));
    if (row.at("parameter") == "k") k[row.at("region")].push_back(v);
    if (row.at("parameter") == "K") big_k[row.at("region")].push_back(v);
    if (row.at("parameter") == "n") n[row.at("region")].push_back(v);
  }
  ASSERT_EQ(k["soft"].size(), 6u);
  ASSERT_EQ(k["hard"].size(), 6u);
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  auto range = [](const std::vector<double>& v) { return std::minmax_element(v.begin(), v.end()); };
  const auto [ks_lo, ks_hi] = range(k["soft"]);
  const auto [kh_lo, kh_hi] = range(k["hard"]);
  const auto [Ks_lo, Ks_hi] = range(big_k["soft"]);
  const auto [Kh_lo, Kh_hi] = range(big_k["hard"]);
  std::vector<double> ds(kKSoft.begin(), kKSoft.end()), dh(kKHard.begin(), kKHard.end());
  std::printf(
      "Hunt-Crossley k (N/cm^n): ours soft %.3f..%.3f (mean %.3f, n mean %.3f), hard %.3f..%.3f (mean %.3f, "
      "n mean %.3f); phantom truth 5.0 / 9.5 with n = 1.5; dissertation Table 2.3 soft %.3f..%.3f (mean "
      "%.3f), calcified artery %.3f..%.3f (mean %.3f)\n",
      *ks_lo, *ks_hi, mean(k["soft"]), mean(n["soft"]), *kh_lo, *kh_hi, mean(k["hard"]), mean(n["hard"]),
      *std::min_element(ds.begin(), ds.end()), *std::max_element(ds.begin(), ds.end()), mean(ds),
      *std::min_element(dh.begin(), dh.end()), *std::max_element(dh.begin(), dh.end()), mean(dh));
  const double truth_soft = 5000 * std::pow(0.003, 1.5), truth_hard = 9500 * std::pow(0.003, 1.5);
  std::printf(
      "K = k x_c^n at 3 mm (N): soft %.3f..%.3f (mean %.3f), hard %.3f..%.3f (mean %.3f); phantom truth %.3f / "
      "%.3f\n",
      *Ks_lo, *Ks_hi, mean(big_k["soft"]), *Kh_lo, *Kh_hi, mean(big_k["hard"]), truth_soft, truth_hard);
  EXPECT_LT(*ks_hi, *kh_lo) << "every lump trial's k above every soft trial's";
  EXPECT_LT(*Ks_hi, *Kh_lo) << "and the stiffness index too";
  // The sensor detects contact a few tenths of a millimetre into the tissue (the 0.002 N^2 rule),
  // which the offset a0 and a somewhat smaller n absorb, so k and n differ from the phantom's;
  // K at 3 mm (inside every trial's range) is the quasi-static force there, which the phantom
  // gives as 5000 (0.003)^1.5 = 0.82 N soft and 9500 (0.003)^1.5 = 1.56 N over the lump: within 15 %.
  EXPECT_NEAR(mean(big_k["soft"]), truth_soft, 0.15 * truth_soft);
  EXPECT_NEAR(mean(big_k["hard"]), truth_hard, 0.15 * truth_hard);
}

/// Measured force against indentation of the first soft and the first hard trial, with the
/// Hunt-Crossley fit evaluated on the same samples.
TEST_F(PalpationTrials, PlotsMeasuredAndFittedForceIndentation) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir_ / "trials")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  const int w = 900, h = 600, left = 80, right = 30, top = 50, bottom = 70;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double x_max = 0.006, f_max = 3.0;
  auto px = [&](double x, double f) {
    return cv::Point(left + static_cast<int>((w - left - right) * x / x_max),
                     h - bottom - static_cast<int>((h - top - bottom) * f / f_max));
  };
  cv::rectangle(img, px(0, f_max), px(x_max, 0), cv::Scalar(0, 0, 0), 1);
  for (int i = 0; i <= 6; ++i) {
    cv::putText(img, std::to_string(i), px(i * 1e-3, 0) + cv::Point(-5, 22), cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0});
  }
  for (int i = 0; i <= 3; ++i) {
    cv::putText(img, std::to_string(i), px(0, i) + cv::Point(-25, 5), cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0});
  }
  cv::putText(img, "indentation x (mm)", cv::Point(w / 2 - 80, h - 20), cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0});
  cv::putText(img, "f (N)", cv::Point(15, top - 15), cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0});
  cv::putText(img, "palpation trials: measured (dots), Hunt-Crossley fit (line); red lump, green soft",
              cv::Point(left, 30), cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0});
  int drawn = 0;
  for (const Region region : {Region::kSoft, Region::kHard}) {
    for (const fs::path& file : files) {
      const Trial t = ReadTrialCsv(file);
      if (t.region != region) continue;
      const FitResult fit = FitHuntCrossley(t.samples);
      ASSERT_TRUE(fit.ok()) << fit.message;
      const cv::Scalar measured = region == Region::kHard ? cv::Scalar(160, 160, 255) : cv::Scalar(160, 230, 160);
      const cv::Scalar model = region == Region::kHard ? cv::Scalar(0, 0, 200) : cv::Scalar(0, 140, 0);
      for (std::size_t i = 0; i < t.samples.size(); i += 5) {
        cv::circle(img, px(t.samples[i].x, t.samples[i].f), 2, measured, cv::FILLED);
      }
      for (std::size_t i = 5; i < t.samples.size(); i += 5) {
        cv::line(img, px(t.samples[i - 5].x, Force(ModelId::kHuntCrossley, fit.theta, t.samples[i - 5])),
                 px(t.samples[i].x, Force(ModelId::kHuntCrossley, fit.theta, t.samples[i])), model, 2);
      }
      ++drawn;
      break;
    }
  }
  EXPECT_EQ(drawn, 2);
  const fs::path png = fs::path(RSOI_FIGURE_DIR) / "palpation_trials_hunt_crossley.png";
  ASSERT_TRUE(cv::imwrite(png.string(), img));
  std::printf("figure: %s\n", png.c_str());
}

}  // namespace
}  // namespace rsoi::tissue
