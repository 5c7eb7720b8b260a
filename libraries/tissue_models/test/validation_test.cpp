// The validation tables on synthetic Hunt-Crossley trials (soft and hard), and the
// rsoi-tissue-validate tool's errors and outputs.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "rsoi/tissue/synthetic.hpp"
#include "rsoi/tissue/validation.hpp"

namespace rsoi::tissue {
namespace {

namespace fs = std::filesystem;

Eigen::VectorXd Hc(double k_cm, double n) {
  const Eigen::VectorXd cm = (Eigen::VectorXd(4) << 0.02, k_cm, 0.1 * k_cm, n).finished();
  return ConvertParameters(ModelId::kHuntCrossley, cm, Units::kDissertation, Units::kSI);
}

std::vector<Trial> Trials() {
  std::vector<Trial> trials;
  for (int i = 0; i < 4; ++i) {
    const SyntheticOptions o{.depth = 0.004 + 0.0005 * i, .seed = static_cast<std::uint64_t>(10 + i)};
    trials.push_back(
        SyntheticTrial(ModelId::kHuntCrossley, Hc(5.0 + 0.2 * i, 1.5), o, Region::kSoft, "soft_" + std::to_string(i)));
    trials.push_back(
        SyntheticTrial(ModelId::kHuntCrossley, Hc(9.5 - 0.2 * i, 1.5), o, Region::kHard, "hard_" + std::to_string(i)));
  }
  return trials;
}

TEST(Validation, HuntCrossleyDataAreBestFittedByHuntCrossley) {
  const ValidationReport r = Validate(Trials());
  ASSERT_EQ(r.models.size(), 7u);
  ASSERT_TRUE(r.failures.empty()) << r.failures.front();
  for (std::size_t region = 0; region < 2; ++region) {
    EXPECT_EQ(r.self[6][region].sets, 4);
    EXPECT_EQ(r.cross[6][region].sets, 16) << "n^2 sets";
    // Self-validation error of the true model is the noise: E|N(0, 0.003)| = 0.0024 N.
    EXPECT_NEAR(r.self[6][region].mean, 0.003 * std::sqrt(2.0 / 3.14159265), 0.0002);
    for (std::size_t m = 0; m + 1 < 7; ++m) {
      EXPECT_GE(r.self[m][region].mean, r.self[6][region].mean * 0.999) << Info(r.models[m]).name;
    }
  }
  EXPECT_GT(r.cross[6][1].mean, r.self[6][1].mean) << "other trials' parameters fit worse";
  const Separation k = HuntCrossleySeparation(r, false, Units::kDissertation);
  EXPECT_TRUE(k.separated());
  EXPECT_NEAR(k.soft_min, 5.0, 0.1);
  EXPECT_NEAR(k.hard_max, 9.5, 0.2);
  EXPECT_TRUE(HuntCrossleySeparation(r, true, Units::kSI).separated());
}

TEST(Validation, AFailedFitIsListedAndLeftOutOfTheTables) {
  std::vector<Trial> trials = Trials();
  Trial flat = trials[0];  // soft; the tool never leaves the surface
  flat.name = "flat";
  for (Sample& s : flat.samples) s = Sample{0.0, 0.0, 0.0, s.f};
  trials.push_back(flat);
  const ValidationReport r = Validate(trials);
  EXPECT_EQ(r.self[6][0].failed, 1);
  EXPECT_EQ(r.self[6][0].sets, 4);
  EXPECT_EQ(r.cross[6][0].sets, 4 * 5) << "4 fitted soft trials applied to all 5 soft trials";
  ASSERT_FALSE(r.failures.empty());
  EXPECT_EQ(r.failures.back(),
            "flat: hunt_crossley: degenerate data: 0 samples with x > 0 (need at least 4 to identify k, lambda and n)");
  std::ostringstream md;
  WriteMarkdown(r, md, Units::kSI);
  EXPECT_NE(md.str().find("| 7 | Hunt-Crossley | "), std::string::npos);
  EXPECT_NE(md.str().find("(failed fits: 1)"), std::string::npos);
  EXPECT_NE(md.str().find("- flat: hunt_crossley: degenerate data"), std::string::npos);
}

TEST(Validation, UnlabelledTrialIsRefused) {
  std::vector<Trial> trials = Trials();
  trials[3].region = Region::kUnknown;
  EXPECT_THROW((void)Validate(trials), std::invalid_argument);
}

TEST(Validation, MarkdownHasBothTablesParametersAndSeparation) {
  std::ostringstream md;
  WriteMarkdown(Validate(Trials()), md, Units::kDissertation);
  const std::string s = md.str();
  EXPECT_NE(s.find("# Tissue model validation: 8 trials (4 soft, 4 hard)"), std::string::npos);
  EXPECT_NE(s.find("## Self-validation"), std::string::npos);
  EXPECT_NE(s.find("## Cross-validation"), std::string::npos);
  EXPECT_NE(s.find("| 7 | Hunt-Crossley | 0.00"), std::string::npos);
  EXPECT_NE(s.find("| trial | region | a0 (N) | k (N/cm^n) | lambda (N s/cm^(n+1)) | n (1) | K (N) |"),
            std::string::npos);
  for (const char* quantity : {"| k (N/cm^n) | ", "| K (N) | "}) {
    const std::size_t row = s.find(quantity, s.find("## Hunt-Crossley stiffness by region"));
    ASSERT_NE(row, std::string::npos) << quantity;
    EXPECT_EQ(s.substr(s.find('\n', row) - 7, 7), "| yes |") << s.substr(row, s.find('\n', row) - row);
  }
}

std::string RunTool(const std::string& args, int* code) {
  FILE* p = popen((std::string(RSOI_TISSUE_VALIDATE) + " " + args + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

class Tool : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("rsoi_tissue_tool_" + std::to_string(getpid()) + "_" +
                                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "trials");
    for (Trial t : Trials()) {
      t.region = Region::kUnknown;  // labelled by the file name
      WriteTrialCsv(t, dir_ / "trials" / (t.name + ".csv"));
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(Tool, FitsADirectoryLabelledByFileNameAndWritesTheTables) {
  int code = 0;
  const std::string out = RunTool("fit " + (dir_ / "trials").string() + " --out " + (dir_ / "tables").string(), &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("8 trials (4 soft, 4 hard)"), std::string::npos) << out;
  for (const char* f :
       {"tables.md", "self_validation.csv", "cross_validation.csv", "parameters.csv", "trial_errors.csv"}) {
    EXPECT_TRUE(fs::exists(dir_ / "tables" / f)) << f;
  }
  std::ifstream self(dir_ / "tables" / "self_validation.csv");
  std::string header;
  std::getline(self, header);
  EXPECT_EQ(header, "model_number,model,region,mean_abs_error_n,std_abs_error_n,sets,failed_fits");
}

TEST_F(Tool, BadCsvIsReportedWithFileLineAndColumn) {
  std::ofstream(dir_ / "trials" / "soft_bad.csv") << "t,x,xdot,xddot,f\n0,0,0,0,0\n0.001,0.001,0.01,0,oops\n";
  int code = 0;
  const std::string out = RunTool("fit " + (dir_ / "trials").string(), &code);
  EXPECT_EQ(code, 1);
  EXPECT_EQ(out, "rsoi-tissue-validate: error: " + (dir_ / "trials" / "soft_bad.csv").string() +
                     ":3: column 5 (f): expected a finite number, got \"oops\"\n");
}

TEST_F(Tool, UnlabelledFileNamesThePatterns) {
  fs::copy_file(dir_ / "trials" / "soft_0.csv", dir_ / "trial_x.csv");
  int code = 0;
  const std::string out = RunTool("fit " + (dir_ / "trial_x.csv").string(), &code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.find("trial_x.csv: no soft/hard label: no region column, and the file name matches neither "
                     "--soft-pattern \"soft\" nor --hard-pattern \"hard|lump\" (or give --label soft|hard)"),
            std::string::npos)
      << out;
  EXPECT_NE(RunTool("fit --label soft " + (dir_ / "trial_x.csv").string(), &code).find("1 trials (1 soft, 0 hard)"),
            std::string::npos);
  EXPECT_EQ(code, 0);
}

}  // namespace
}  // namespace rsoi::tissue
