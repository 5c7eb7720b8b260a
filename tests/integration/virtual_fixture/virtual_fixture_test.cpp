// manifests/virtual_fixture.json run by the rsoi binary in both modes. With the fixture the slave
// tip stays within the stated bound below the virtual wall (and off the tissue) inside the
// forbidden region; in mode teleoperation the same script goes through the wall to the tissue.
// Two runs are byte-identical. Figure: virtual_fixture_fig_4_15.png in this test's build directory.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

namespace fs = std::filesystem;

int RunRsoi(const std::string& args) {
  const int status = std::system((std::string(RSOI_BINARY) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path Dir(const std::string& tag) {
  const fs::path d = fs::path(::testing::TempDir()) / ("rsoi_vf_" + std::to_string(getpid()) + "_" + tag);
  fs::remove_all(d);
  return d;
}

// The bound stated in the README section: the operator traces with 0.5 N against a 160 N/m wall,
// i.e. 3.1 mm at rest, plus how far the reconstructed and filtered wall lies below the true one
// (about 2 mm here), plus up to 2 mm of touch-down overshoot and lag of the master-slave loop.
constexpr double kPenetrationBoundM = 0.008;
constexpr double kSpringM = 0.5 / 160.0, kOvershootM = 0.002;

TEST(VirtualFixtureDemo, TheFixtureKeepsTheSlaveAboveTheWallAndTeleoperationAloneDoesNot) {
  const fs::path vf = Dir("vf"), vf2 = Dir("vf2"), tele = Dir("tele");
  ASSERT_EQ(RunRsoi("run manifests/virtual_fixture.json --out " + vf.string()), 0);
  ASSERT_EQ(RunRsoi("run manifests/virtual_fixture.json --mode teleoperation --out " + tele.string()), 0);
  const auto m = nlohmann::json::parse(Slurp(vf / "metrics.json"));
  const auto t = nlohmann::json::parse(Slurp(tele / "metrics.json"));
  std::cout << "virtual_fixture: " << m.dump() << "\nteleoperation:   " << t.dump() << "\n";

  EXPECT_TRUE(m["fixture_active"].get<bool>());
  EXPECT_GT(m["ticks_inside_region"].get<int>(), 3000) << "the path must cross the region";
  EXPECT_LE(m["penetration_max_m"].get<double>(), kPenetrationBoundM);
  EXPECT_LE(m["penetration_max_m"].get<double>(),
            kSpringM + m["surface_below_truth_max_m"].get<double>() + kOvershootM);
  EXPECT_EQ(m["tissue_penetration_max_m"].get<double>(), 0.0) << "inside the region the slave never touches the tissue";
  EXPECT_GT(m["cloud_points"].get<int>(), 100);
  // Plane fits over 12 mm (the plugin's default normal_method) of the cloud a 9 px window
  // matches: 4.66 / 11.6 degrees (with the dissertation's 13 px window 5.14 / 12.1, its normal
  // average filter 9.26 / 26.8; libraries/frvf/README.md). The target: 5 / 30.
  EXPECT_LT(m["normal_error_deg_mean"].get<double>(), 5.0);
  EXPECT_LT(m["normal_error_deg_max"].get<double>(), 13.0);

  EXPECT_FALSE(t["fixture_active"].get<bool>());
  EXPECT_GT(t["ticks_inside_region"].get<int>(), 3000);
  EXPECT_GT(t["penetration_max_m"].get<double>(), 0.009) << "without the fixture the tip reaches the tissue";
  EXPECT_TRUE(t["normal_error_deg_mean"].is_null());

  // Fig. 4.15: with the fixture (top), without (bottom).
  const cv::Mat top = cv::imread((vf / "trajectory.png").string()),
                bottom = cv::imread((tele / "trajectory.png").string());
  ASSERT_FALSE(top.empty());
  ASSERT_FALSE(bottom.empty());
  cv::Mat both;
  cv::Mat b2;
  cv::resize(bottom, b2, cv::Size(top.cols, bottom.rows * top.cols / bottom.cols));
  cv::vconcat(top, b2, both);
  cv::imwrite(std::string(RSOI_FIGURE_DIR) + "/virtual_fixture_fig_4_15.png", both);

  // Determinism: a second run of the fixture mode writes the same bytes.
  ASSERT_EQ(RunRsoi("run manifests/virtual_fixture.json --out " + vf2.string()), 0);
  for (const char* f : {"metrics.json", "slave_cp.csv", "fixture_force.csv", "force.csv"}) {
    const std::string a = Slurp(vf / f);
    EXPECT_GT(a.size(), 100u) << f;
    EXPECT_EQ(a, Slurp(vf2 / f)) << f;
  }
}

}  // namespace
