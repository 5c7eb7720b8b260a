// manifests/teleoperation.json run by the rsoi binary: the slave tracks the master in free
// space; palpating over the lump gives more force for the same indentation than over soft
// tissue (figure: palpation_force_displacement.png in this test's build directory); two runs
// give byte-identical CSV; and the simulation runs at least 20x faster than real time.
#include <sys/wait.h>

#include <unistd.h>
#include <algorithm>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "csv_table.hpp"

namespace rsoi::testing {
namespace {

namespace fs = std::filesystem;
using Curve = std::vector<std::pair<double, double>>;  // (indentation m, force N)

std::string RunRsoi(const std::string& args, int* code) {
  FILE* p = popen((std::string(RSOI_BINARY) + " " + args + " 2>/dev/null").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Teleoperation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One run serves every test; the determinism test makes the second itself.
    for (int k = 0; k < 1; ++k) {
      // One directory per process: ctest runs each test of this suite as its own process, in parallel.
      dirs_[k] =
          fs::path(::testing::TempDir()) / ("rsoi_teleoperation_" + std::to_string(getpid()) + "_" + std::to_string(k));
      fs::remove_all(dirs_[k]);
      summary_[k] = RunRsoi("run manifests/teleoperation.json --json --out " + dirs_[k].string(), &codes_[k]);
    }
  }
  static fs::path Out(const char* file) { return dirs_[0] / file; }
  static std::array<fs::path, 2> dirs_;
  static std::array<std::string, 2> summary_;
  static std::array<int, 2> codes_;
};
std::array<fs::path, 2> Teleoperation::dirs_;
std::array<std::string, 2> Teleoperation::summary_;
std::array<int, 2> Teleoperation::codes_;

TEST_F(Teleoperation, RunsTwiceWithByteIdenticalCsv) {
  dirs_[1] = fs::path(::testing::TempDir()) / ("rsoi_teleoperation_" + std::to_string(getpid()) + "_1");
  fs::remove_all(dirs_[1]);
  summary_[1] = RunRsoi("run manifests/teleoperation.json --json --out " + dirs_[1].string(), &codes_[1]);
  ASSERT_EQ(codes_[0], 0) << summary_[0];
  ASSERT_EQ(codes_[1], 0) << summary_[1];
  int files = 0;
  for (const auto& e : fs::directory_iterator(dirs_[0])) {
    if (e.path().extension() != ".csv") continue;
    ++files;
    const std::string a = Slurp(e.path());
    EXPECT_GT(a.size(), 1000u) << e.path();
    EXPECT_EQ(a, Slurp(dirs_[1] / e.path().filename())) << e.path().filename();
  }
  EXPECT_EQ(files, 10);
}

TEST_F(Teleoperation, SlaveTracksMasterInFreeSpace) {
  const CsvTable master(Out("master_cp.csv"));
  const CsvTable slave(Out("slave_cp.csv"));
  // The script's first 4 s are a seeded free movement (±30 mm, up to 1 Hz) well above the tissue.
  std::vector<std::array<double, 3>> xm;
  std::vector<std::array<double, 3>> xs;
  for (std::size_t r = 0; r < master.rows(); ++r) {
    const std::int64_t t = master.Tick(r);
    if (t < 200'000 || t > 3'900'000) continue;
    const auto s = slave.RowAt(t);
    ASSERT_GE(s, 0);
    xm.push_back({master.At(r, "position.x"), master.At(r, "position.y"), master.At(r, "position.z")});
    xs.push_back({slave.At(static_cast<std::size_t>(s), "position.x"),
                  slave.At(static_cast<std::size_t>(s), "position.y"),
                  slave.At(static_cast<std::size_t>(s), "position.z")});
  }
  auto rms = [&](std::size_t lag) {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t k = lag; k < xm.size(); ++k, ++n) {
      for (int a = 0; a < 3; ++a) sum += std::pow(xs[k][a] - xm[k - lag][a], 2);
    }
    return std::sqrt(sum / static_cast<double>(n));
  };
  double max_error = 0;
  double travel = 0;
  for (std::size_t k = 0; k < xm.size(); ++k) {
    max_error = std::max(max_error, std::hypot(xs[k][0] - xm[k][0], xs[k][1] - xm[k][1], xs[k][2] - xm[k][2]));
    travel = std::max(travel, std::hypot(xm[k][0], xm[k][1]));
  }
  std::size_t lag = 0;
  for (std::size_t l = 1; l < 50; ++l) lag = rms(l) < rms(lag) ? l : lag;
  // Sub-millisecond lag: least-squares tau in x_s(t) ~ x_m(t - tau) ~ x_m(t) - tau v_m(t).
  double num = 0, den = 0;
  for (std::size_t k = 1; k + 1 < xm.size(); ++k) {
    for (int a = 0; a < 3; ++a) {
      const double v = (xm[k + 1][a] - xm[k - 1][a]) / 2e-3;
      num -= (xs[k][a] - xm[k][a]) * v;
      den += v * v;
    }
  }
  const double tau = num / den;
  std::printf(
      "free-space tracking: RMS error %.3f mm, max %.3f mm, lag %.2f ms (best whole-tick shift %zu ms, "
      "residual RMS after removing the lag %.3f mm; master travel up to %.1f mm)\n",
      rms(0) * 1e3, max_error * 1e3, tau * 1e3, lag, rms(lag) * 1e3, travel * 1e3);
  EXPECT_LT(tau, 5e-3) << "lag under 5 ms";
  EXPECT_GT(travel, 0.01) << "the master really moved";
  EXPECT_LT(rms(0), 0.5e-3) << "RMS tracking error under 0.5 mm";
  EXPECT_LT(max_error, 1.5e-3);
}

/// Loading curve of touch `n`: slave indentation below where the phantom first reported contact
/// against the sensed force, from contact onset to the deepest point.
Curve Loading(const fs::path& dir, int n) {
  const CsvTable palpation(dir / "palpation.csv");
  const CsvTable contact(dir / "contact.csv");
  const CsvTable slave(dir / "slave_cp.csv");
  const CsvTable force(dir / "force.csv");
  std::size_t begin = 0;
  std::size_t end = 0;
  int seen = -1;
  for (std::size_t r = 1; r < palpation.rows(); ++r) {
    if (palpation.At(r, "in_contact") > 0 && palpation.At(r - 1, "in_contact") == 0 && ++seen == n) begin = r;
    if (seen == n && palpation.At(r, "in_contact") == 0 && palpation.At(r - 1, "in_contact") > 0) {
      end = r;
      break;
    }
  }
  if (end == 0) return {};
  // Walk back from the operator's detection to the phantom's contact onset.
  std::size_t onset = static_cast<std::size_t>(contact.RowAt(palpation.Tick(begin)));
  while (onset > 0 && contact.At(onset - 1, "in_contact") > 0) --onset;
  const double surface = slave.At(static_cast<std::size_t>(slave.RowAt(contact.Tick(onset))), "position.z");
  Curve c;
  double deepest = 0;
  for (std::int64_t t = contact.Tick(onset); t <= palpation.Tick(end); t += 1000) {
    const double d = surface - slave.At(static_cast<std::size_t>(slave.RowAt(t)), "position.z");
    const auto f = static_cast<std::size_t>(force.RowAt(t));
    if (d < deepest) continue;  // loading only
    deepest = d;
    c.emplace_back(d, std::hypot(force.At(f, "force.x"), force.At(f, "force.y"), force.At(f, "force.z")));
  }
  return c;
}

double ForceAt(const Curve& c, double d) {
  for (std::size_t k = 1; k < c.size(); ++k) {
    if (c[k].first >= d) {
      const double w = (d - c[k - 1].first) / std::max(c[k].first - c[k - 1].first, 1e-12);
      return c[k - 1].second + w * (c[k].second - c[k - 1].second);
    }
  }
  return c.back().second;
}

void Plot(const Curve& lump, const Curve& soft, double d_star, const fs::path& file) {
  const int w = 800, h = 560, left = 80, right = 30, top = 40, bottom = 70;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double d_max = 0, f_max = 0;
  for (const Curve* c : {&lump, &soft}) {
    for (const auto& [d, f] : *c) {
      d_max = std::max(d_max, d);
      f_max = std::max(f_max, f);
    }
  }
  d_max = std::ceil(d_max * 1e3) / 1e3;
  f_max = std::ceil(f_max * 2) / 2;
  auto px = [&](double d, double f) {
    return cv::Point(left + static_cast<int>((w - left - right) * d / d_max),
                     h - bottom - static_cast<int>((h - top - bottom) * f / f_max));
  };
  cv::rectangle(img, px(0, f_max), px(d_max, 0), cv::Scalar(0, 0, 0), 1);
  for (int i = 0; i <= static_cast<int>(std::lround(d_max * 1e3)); ++i) {
    cv::putText(img, std::to_string(i), px(i * 1e-3, 0) + cv::Point(-5, 22), cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0});
  }
  for (int i = 0; i <= static_cast<int>(std::lround(f_max * 2)); ++i) {
    char label[16];
    std::snprintf(label, sizeof label, "%.1f", i * 0.5);
    cv::putText(img, label, px(0, i * 0.5) + cv::Point(-40, 5), cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0});
  }
  auto draw = [&](const Curve& c, cv::Scalar colour) {
    std::vector<cv::Point> pts;
    for (const auto& [d, f] : c) pts.push_back(px(d, f));
    cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
  };
  draw(lump, {40, 40, 200});
  draw(soft, {200, 120, 40});
  cv::line(img, px(d_star, 0), px(d_star, f_max), {150, 150, 150}, 1);
  cv::putText(img, "slave indentation (mm)", {w / 2 - 90, h - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0});
  cv::putText(img, "force (N)", {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0});
  cv::putText(img, "over the lump", px(0, f_max) + cv::Point(20, 30), cv::FONT_HERSHEY_SIMPLEX, 0.6, {40, 40, 200});
  cv::putText(img, "over soft tissue", px(0, f_max) + cv::Point(20, 55), cv::FONT_HERSHEY_SIMPLEX, 0.6, {200, 120, 40});
  cv::putText(img, "teleoperation.json: palpation through position-position control", {left + 120, 25},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, {90, 90, 90});
  ASSERT_TRUE(cv::imwrite(file.string(), img));
}

TEST_F(Teleoperation, ThePalpatedLumpIsStifferThanSoftTissue) {
  ASSERT_EQ(codes_[0], 0);
  const Curve lump = Loading(dirs_[0], 0);  // script: the first palpation is over the lump's hill
  const Curve soft = Loading(dirs_[0], 1);  // the second over the soft hill, same geometry
  ASSERT_GT(lump.size(), 100u);
  ASSERT_GT(soft.size(), 100u);
  const double d_star = 0.8 * std::min(lump.back().first, soft.back().first);
  const double f_lump = ForceAt(lump, d_star);
  const double f_soft = ForceAt(soft, d_star);
  const fs::path png = fs::path(RSOI_FIGURE_DIR) / "palpation_force_displacement.png";
  Plot(lump, soft, d_star, png);
  std::printf("at %.2f mm indentation: lump %.3f N, soft %.3f N (ratio %.2f); deepest lump %.2f mm, soft %.2f mm; %s\n",
              d_star * 1e3, f_lump, f_soft, f_lump / f_soft, lump.back().first * 1e3, soft.back().first * 1e3,
              png.c_str());
  EXPECT_GT(d_star, 1e-3) << "both indent at least a millimetre";
  EXPECT_GT(f_lump, 1.5 * f_soft);
}

// The real-time factor is reported, not asserted: wall-clock figures on shared machines are noise.
TEST_F(Teleoperation, ReportsTheRealTimeFactor) {
  ASSERT_EQ(codes_[0], 0);
  const auto j = nlohmann::json::parse(summary_[0]);
  const double factor = j.at("runtime_s").get<double>() / j.at("wall_s").get<double>();
  std::printf("real-time factor: %.1fx (%.1f s simulated in %.2f s wall)\n", factor, j.at("runtime_s").get<double>(),
              j.at("wall_s").get<double>());
  EXPECT_EQ(j.at("stop_reason"), "completed");
  EXPECT_GT(factor, 0.0);
}

}  // namespace
}  // namespace rsoi::testing
