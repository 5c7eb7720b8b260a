// manifests/teleoperation_model_based.json run by the rsoi binary: the scripted operator palpates
// the soft hill and the lump once per mode (position_position 0-12 s, Controller II 12-24 s,
// Controller I 24-36 s). Per mode, in contact: the force tracking error |felt - environment|,
// the position tracking error, and the stiffness the operator feels against the tissue's
// (slopes of force over position). Figure: teleoperation_model_based_forces.png in this test's
// build directory (environment and felt force over time, one panel per mode).
#include <sys/wait.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "csv_table.hpp"

namespace rsoi::testing {
namespace {

namespace fs = std::filesystem;

struct Mode {
  const char* name;
  double from_s, to_s;
};
constexpr std::array<Mode, 3> kModes = {
    {{"position_position", 0.0, 12.0}, {"controller_2", 12.0, 24.0}, {"controller_1", 24.0, 36.0}}};

struct ModeResult {
  int contact_ticks = 0;
  double force_error_n = 0.0;   ///< mean |felt - environment| in contact
  double env_stiffness = 0.0;   ///< slope of the environment force over the slave's indentation
  double felt_stiffness = 0.0;  ///< slope of the felt force over the master's
};

double Slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(x.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  return sxy / sxx;
}

class TeleoperationModelBased : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(::testing::TempDir()) / ("rsoi_teleop_model_based_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    const std::string cmd = std::string(RSOI_BINARY) + " run manifests/teleoperation_model_based.json --json --out " +
                            dir_.string() + " 2>/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    std::array<char, 4096> buf{};
    std::size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) summary_.append(buf.data(), n);
    const int status = pclose(p);
    code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  static ModeResult Analyse(const Mode& mode) {
    const CsvTable force(dir_ / "force.csv"), felt(dir_ / "master_cf.csv"), contact(dir_ / "contact.csv");
    const CsvTable xm(dir_ / "master_cp.csv"), xs(dir_ / "slave_cp.csv");
    ModeResult r;
    std::vector<double> ds, fe, dm, fm;
    for (std::size_t i = 0; i < force.rows(); ++i) {
      const double t = static_cast<double>(force.Tick(i)) * 1e-6;
      if (t < mode.from_s || t >= mode.to_s || contact.At(i, "in_contact") < 0.5) continue;
      ++r.contact_ticks;
      r.force_error_n += std::abs(felt.At(i, "force.z") - force.At(i, "force.z"));
      if (force.At(i, "force.z") < 0.2) continue;  // the slopes on the indentation proper
      ds.push_back(-xs.At(i, "position.z"));
      fe.push_back(force.At(i, "force.z"));
      dm.push_back(-xm.At(i, "position.z"));
      fm.push_back(felt.At(i, "force.z"));
    }
    r.force_error_n /= std::max(1, r.contact_ticks);
    if (ds.size() > 10) r.env_stiffness = Slope(ds, fe), r.felt_stiffness = Slope(dm, fm);
    return r;
  }
  static fs::path dir_;
  static std::string summary_;
  static int code_;
};
fs::path TeleoperationModelBased::dir_;
std::string TeleoperationModelBased::summary_;
int TeleoperationModelBased::code_ = -1;

TEST_F(TeleoperationModelBased, RunsEveryModeWithoutAnError) {
  ASSERT_EQ(code_, 0) << summary_;
  const auto s = nlohmann::json::parse(summary_);
  for (const auto& i : s.at("instances")) EXPECT_EQ(i.at("errors").get<int>(), 0) << i.dump();
}

TEST_F(TeleoperationModelBased, EachModePalpatesBothHills) {
  ASSERT_EQ(code_, 0) << summary_;
  for (const Mode& m : kModes) EXPECT_GT(Analyse(m).contact_ticks, 3000) << m.name;
}

// Controllers I and II feel the tissue's stiffness (within 10 %); position-position feels it in
// series with its 400 N/m coupling, clearly softer.
TEST_F(TeleoperationModelBased, ControllersOneAndTwoRenderTheTissueStiffnessPositionPositionASofterOne) {
  ASSERT_EQ(code_, 0) << summary_;
  const ModeResult pp = Analyse(kModes[0]), two = Analyse(kModes[1]), one = Analyse(kModes[2]);
  for (const ModeResult* r : {&pp, &two, &one}) ASSERT_GT(r->env_stiffness, 100.0);
  EXPECT_NEAR(two.felt_stiffness / two.env_stiffness, 1.0, 0.1);
  EXPECT_NEAR(one.felt_stiffness / one.env_stiffness, 1.0, 0.1);
  EXPECT_LT(pp.felt_stiffness / pp.env_stiffness, 0.85);
  std::printf(
      "felt / environment stiffness: position_position %.3f (%.0f / %.0f N/m), controller_2 %.3f, "
      "controller_1 %.3f; force tracking error |felt - env| in contact: %.4f, %.4f, %.4f N\n",
      pp.felt_stiffness / pp.env_stiffness, pp.felt_stiffness, pp.env_stiffness, two.felt_stiffness / two.env_stiffness,
      one.felt_stiffness / one.env_stiffness, pp.force_error_n, two.force_error_n, one.force_error_n);
}

TEST_F(TeleoperationModelBased, ControllersOneAndTwoTrackPositionFarBetterThanPositionPosition) {
  ASSERT_EQ(code_, 0) << summary_;
  auto mean_error = [](const fs::path& f) {
    const CsvTable t(f);
    double sum = 0.0;
    for (std::size_t i = 0; i < t.rows(); ++i) {
      sum += std::hypot(t.At(i, "value.x"), t.At(i, "value.y"), t.At(i, "value.z"));
    }
    return sum / static_cast<double>(t.rows());
  };
  const double pp = mean_error(dir_ / "tracking_error_pp.csv");
  EXPECT_LT(mean_error(dir_ / "tracking_error_controller_1.csv"), pp / 5.0);
  EXPECT_LT(mean_error(dir_ / "tracking_error_controller_2.csv"), pp / 5.0);
}

// The figure: environment force (black) and felt force (red) over each mode's window.
TEST_F(TeleoperationModelBased, PlotsEnvironmentAndFeltForcePerMode) {
  ASSERT_EQ(code_, 0) << summary_;
  const CsvTable force(dir_ / "force.csv"), felt(dir_ / "master_cf.csv");
  const int w = 420, h = 260, pad = 40;
  cv::Mat img(h + 2 * pad, 3 * (w + pad) + pad, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t k = 0; k < kModes.size(); ++k) {
    const int x0 = pad + static_cast<int>(k) * (w + pad);
    cv::rectangle(img, cv::Rect(x0, pad, w, h), cv::Scalar(0, 0, 0));
    cv::putText(img, std::string(kModes[k].name) + " (force N, 0..2.5, over 12 s)", cv::Point(x0, pad - 10),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    auto at = [&](double t, double f) {
      return cv::Point(x0 + static_cast<int>((t - kModes[k].from_s) / 12.0 * w),
                       pad + h - static_cast<int>(std::clamp(f, -0.25, 2.5) / 2.5 * h));
    };
    cv::Point pe, pf;
    bool first = true;
    for (std::size_t i = 0; i < force.rows(); i += 5) {
      const double t = static_cast<double>(force.Tick(i)) * 1e-6;
      if (t < kModes[k].from_s || t >= kModes[k].to_s) continue;
      const cv::Point e = at(t, force.At(i, "force.z")), f = at(t, felt.At(i, "force.z"));
      if (!first) {
        cv::line(img, pe, e, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
        cv::line(img, pf, f, cv::Scalar(0, 0, 220), 1, cv::LINE_AA);
      }
      pe = e, pf = f, first = false;
    }
  }
  cv::putText(img, "black: environment force on the tool; red: force the master applies to the hand",
              cv::Point(pad, h + pad + 28), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const fs::path out = fs::path(RSOI_FIGURE_DIR) / "teleoperation_model_based_forces.png";
  ASSERT_TRUE(cv::imwrite(out.string(), img));
  EXPECT_GT(fs::file_size(out), 5000u);
}

}  // namespace
}  // namespace rsoi::testing
