// rls_hunt_crossley on the simulated testbed: a scripted operator palpates the prostate phantom's
// lump hill, then its soft hill, through position-position teleoperation (the setting of
// manifests/teleoperation.json), with the force sensor's default noise; the estimator reads the
// slave's measured_cp / measured_cv and the force sensor's wrench and contact. Writes the
// estimates over time as a PNG in the build tree.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <rsoi/phantom/phantom.hpp>

#include "estimator_plugin_tests.hpp"

namespace rsoi::estimation::testing {
namespace {

using nlohmann::json;
using Trace = std::vector<msg::TissueEstimate>;

json Palpate(double x) {
  return {{"action", "palpate"},  {"at", {x, 0.0, 0.0}}, {"depth_m", 0.005},
          {"indent_time_s", 1.0}, {"hold_s", 0.5},       {"lift_time_s", 0.6}};
}

json TestbedManifest(const json& script = json::array({Palpate(0.035), Palpate(-0.035)}), double duration_s = 9.0) {
  json m = rsoi::testing::DeploymentHarness::Manifest(duration_s);
  m["seed"] = 2011;
  const json origin = {-0.07, -0.06, -0.04};  // as teleoperation.json: lump hill top at (0.035, 0, -0.010)
  m["instances"] = {
      {{"id", "operator"},
       {"plugin", "scripted"},
       {"config",
        {{"hand_stiffness_n_per_m", 800},
         {"hand_damping_ns_per_m", 10},
         {"contact_force_n", 0.15},
         {"script", script}}}},
      {{"id", "master"},
       {"plugin", "sim_arm"},
       {"config", {{"mass_kg", 0.075}, {"initial_position", {0.0, 0.0, 0.02}}, {"frame_id", "master"}}}},
      {{"id", "controller"}, {"plugin", "position_position"}, {"config", json::object()}},
      {{"id", "slave"},
       {"plugin", "sim_arm"},
       {"config", {{"mass_kg", 0.136}, {"initial_position", {0.0, 0.0, 0.02}}, {"frame_id", "slave"}}}},
      {{"id", "phantom"},
       {"plugin", "tissue_phantom"},
       {"config", {{"phantom", RSOI_PHANTOM_DIR "/prostate.json"}, {"origin_m", origin}, {"frame_id", "slave"}}}},
      {{"id", "force_sensor"}, {"plugin", "force_sensor"}, {"config", {{"frame_id", "slave"}}}},
      {{"id", "hc"},
       {"plugin", "rls_hunt_crossley"},
       {"config", {{"frame_id", "slave"}, {"initial", {{"k", 7000.0}, {"lambda", 70000.0}}}}}}};
  auto link = [&](const std::string& from, const std::string& to, const json& extra = json::object()) {
    json c = {{"from", from}, {"to", to}};
    c.update(extra);
    m["connections"].push_back(c);
  };
  m["connections"] = json::array();
  const json delayed = {{"delay", 1}};
  link("operator.hand_wrench", "master.external_wrench");
  link("master.measured_cp", "operator.master_cp", delayed);
  link("master.measured_cv", "operator.master_cv", delayed);
  link("master.measured_cf", "operator.felt_cf", delayed);
  link("master.measured_cp", "controller.master_cp");
  link("master.measured_cv", "controller.master_cv");
  link("slave.measured_cp", "controller.slave_cp", delayed);
  link("slave.measured_cv", "controller.slave_cv", delayed);
  link("controller.slave_servo_cf", "slave.servo_cf");
  link("controller.master_servo_cf", "master.servo_cf", delayed);
  link("slave.measured_cp", "phantom.tool_pose");
  link("slave.measured_cv", "phantom.tool_twist");
  link("phantom.wrench", "slave.external_wrench", delayed);
  link("phantom.wrench", "force_sensor.truth");
  link("slave.measured_cp", "force_sensor.tool_pose");
  link("slave.measured_cp", "hc.position");
  link("slave.measured_cv", "hc.velocity");
  link("force_sensor.wrench", "hc.force");
  link("force_sensor.contact", "hc.contact");
  return m;
}

// First tick after `onset` from which k stays within 5% of `truth` until `end` (or end).
std::size_t Settled(const Trace& e, std::size_t onset, std::size_t end, double truth) {
  std::size_t settled = end;
  for (std::size_t i = onset; i < end; ++i) {
    if (std::abs(e[i].stiffness - truth) > 0.05 * truth)
      settled = end;
    else if (settled == end)
      settled = i;
  }
  return settled;
}

void Plot(const Trace& e, const std::vector<std::size_t>& onsets, const std::vector<std::size_t>& releases,
          const double* truth, const std::filesystem::path& file) {
  const int panel_w = 520, h = 560, left = 70, top = 50, bottom = 60, gap = 40;
  const int w = left + 2 * panel_w + gap + 20;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double k_max = 12000.0, t_max = 1.6, n_lo = 1.0, n_hi = 2.0;
  const int k_h = (h - top - bottom) * 2 / 3 - 20, n_top = top + k_h + 40, n_h = h - bottom - n_top;
  for (std::size_t p = 0; p < onsets.size(); ++p) {
    const int x0 = left + static_cast<int>(p) * (panel_w + gap);
    auto px = [&](double t, double v, double lo, double hi, int y0, int ph) {
      return cv::Point(x0 + static_cast<int>(panel_w * std::min(t, t_max) / t_max),
                       y0 + ph - static_cast<int>(ph * std::clamp((v - lo) / (hi - lo), 0.0, 1.0)));
    };
    cv::rectangle(img, {x0, top}, {x0 + panel_w, top + k_h}, {0, 0, 0}, 1);
    cv::rectangle(img, {x0, n_top}, {x0 + panel_w, n_top + n_h}, {0, 0, 0}, 1);
    for (int i = 0; i <= 16; i += 2) {
      char label[8];
      std::snprintf(label, sizeof label, "%.1f", i * 0.1);
      cv::putText(img, label, px(i * 0.1, n_lo, n_lo, n_hi, n_top, n_h) + cv::Point(-10, 20), cv::FONT_HERSHEY_SIMPLEX,
                  0.4, {0, 0, 0});
    }
    for (int k = 0; k <= 12000; k += 2000) {
      cv::putText(img, std::to_string(k), px(0, k, 0, k_max, top, k_h) + cv::Point(-52, 5), cv::FONT_HERSHEY_SIMPLEX,
                  0.4, {0, 0, 0});
    }
    for (double n : {1.0, 1.5, 2.0}) {
      char label[8];
      std::snprintf(label, sizeof label, "%.1f", n);
      cv::putText(img, label, px(0, n, n_lo, n_hi, n_top, n_h) + cv::Point(-35, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  {0, 0, 0});
    }
    // Truth and the 5% band, 0.2 s marker.
    for (double f : {0.95, 1.0, 1.05}) {
      cv::line(img, px(0, truth[p] * f, 0, k_max, top, k_h), px(t_max, truth[p] * f, 0, k_max, top, k_h),
               f == 1.0 ? cv::Scalar(0, 150, 0) : cv::Scalar(170, 220, 170), 1);
    }
    cv::line(img, px(1.5, 0, 0, k_max, top, k_h), px(1.5, 0, 0, k_max, top, k_h), {0, 0, 0}, 1);
    cv::line(img, px(0.2, 0, 0, k_max, top, k_h), px(0.2, k_max, 0, k_max, top, k_h), {150, 150, 150}, 1);
    cv::line(img, px(0, 1.5, n_lo, n_hi, n_top, n_h), px(t_max, 1.5, n_lo, n_hi, n_top, n_h), {0, 150, 0}, 1);
    std::vector<cv::Point> k_pts, n_pts, c_pts;
    for (std::size_t i = onsets[p]; i < releases[p]; ++i) {
      const double t = 1e-3 * static_cast<double>(i - onsets[p]);
      k_pts.push_back(px(t, e[i].stiffness, 0, k_max, top, k_h));
      n_pts.push_back(px(t, e[i].parameters[3], n_lo, n_hi, n_top, n_h));
      if (e[i].converged) c_pts.push_back(px(t, 0, 0, k_max, top, k_h) + cv::Point(0, -3));
    }
    cv::polylines(img, k_pts, false, {200, 60, 30}, 2, cv::LINE_AA);
    cv::polylines(img, n_pts, false, {30, 30, 200}, 2, cv::LINE_AA);
    for (const auto& c : c_pts) cv::circle(img, c, 1, {0, 170, 0}, -1);
    cv::putText(img, p == 0 ? "over the lump (true k 9500)" : "over soft tissue (true k 5000)", {x0 + 10, top - 10},
                cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0});
    cv::putText(img, "k (N/m^n), truth and 5% band green", {x0 + 10, top + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                {200, 60, 30});
    cv::putText(img, "n", {x0 + 10, n_top + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {30, 30, 200});
  }
  cv::putText(img, "time since contact (s); grey line 0.2 s; green dots: converged", {left + 250, h - 15},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0});
  cv::putText(img,
              "rls_hunt_crossley on the testbed: teleoperated palpation of the prostate phantom, default sensor noise",
              {left, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {90, 90, 90});
  ASSERT_TRUE(cv::imwrite(file.string(), img));
}

class TestbedPalpation : public EstimatorPluginTest {
 protected:
  TestbedPalpation() : EstimatorPluginTest("rls_hunt_crossley") {}
};

TEST_F(TestbedPalpation, KConvergesToThePhantomsTrueValueOverSoftTissueAndTheLump) {
  // Palpation 0 over the lump hill, palpation 1 over the soft hill.
  auto& d = h_.Create(TestbedManifest());
  auto& tap = h_.Tap(d, "hc", "estimate");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const Trace e = rsoi::testing::Drain<msg::TissueEstimate>(tap);
  ASSERT_EQ(e.size(), 9000u);
  const auto onsets = Onsets(e);
  ASSERT_EQ(onsets.size(), 2u);
  std::vector<std::size_t> releases;
  for (std::size_t on : onsets) {
    std::size_t r = on;
    while (r < e.size() && e[r].in_contact) ++r;
    releases.push_back(r);
  }
  const double truth[2] = {9500.0, 5000.0};  // phantoms/prostate.json: lump, soft (N/m^1.5, n = 1.5)
  // Initial k = 7000 N/m^1.5 (lambda 70000), neither tissue's value. Measured: both within 5%
  // from 0.049 s after contact, when the warm start restarts Gamma1 from the contact-offset fit's k
  // (without it the lump took 0.269 s, soft tissue 0.123 s).
  const double limit_s[2] = {0.1, 0.1};
  for (std::size_t p = 0; p < 2; ++p) {
    const std::size_t settled = Settled(e, onsets[p], releases[p], truth[p]);
    const double t = 1e-3 * static_cast<double>(settled - onsets[p]);
    std::printf(
        "palpation %zu: contact %.3f s, k within 5%% of %.0f from %.3f s after contact; at release k = %.0f, "
        "n = %.3f, a0 = %.4f N, x0 = %.2f mm, K = %.3f N\n",
        p, 1e-3 * static_cast<double>(onsets[p]), truth[p], t, e[releases[p] - 1].stiffness,
        e[releases[p] - 1].parameters[3], e[releases[p] - 1].parameters[0], 1e3 * e[releases[p] - 1].parameters[4],
        e[releases[p] - 1].stiffness_index);
    EXPECT_LT(settled, releases[p]) << "palpation " << p << " never settled within 5%";
    EXPECT_LE(t, limit_s[p]) << "palpation " << p;
  }
  EXPECT_GT(e[releases[0] - 1].stiffness_index, 1.5 * e[releases[1] - 1].stiffness_index);
  EXPECT_TRUE(AllFinite(e));
  Plot(e, onsets, releases, truth, std::filesystem::path(RSOI_FIGURE_DIR) / "rls_hunt_crossley_testbed.png");
}

// The palpation demo's raster (manifests/palpation.json: 15 x 9 points 7 mm apart over both hills
// and the valley, 3 mm deep in 0.25 s, 0.05 s hold) on the testbed, the estimator starting from
// k = 7000 N/m^1.5 (neither tissue's value). Each palpation's final K (the last converged
// estimate in contact, what the overlay paints) against the phantom's truth at the palpated
// point, and the time after contact from which k stays within 5 % of the truth until release.
struct Scored {
  double fraction = 0.0;   // lump fraction at the contact point
  double error = 0.0;      // relative error of the final K
  double settled_s = 0.0;  // k within 5 % from then to release (the contact time if never)
  bool settled = false;
  double index_settled_s = 0.0;  // the same for K
  bool index_settled = false;
};

std::vector<Scored> ScoreRaster(const Trace& e, const rsoi::phantom::Phantom& phantom, const Eigen::Vector3d& origin) {
  std::vector<Scored> out;
  for (std::size_t i = 1; i < e.size(); ++i) {
    if (!e[i].in_contact || e[i - 1].in_contact) continue;
    const Eigen::Vector2d at = (e[i].contact_location - origin).head<2>();
    const auto truth = phantom.TissueAt(at.x(), at.y(), phantom.lump_depth());
    const double true_index = truth.k * std::pow(0.003, truth.n);
    std::size_t r = i;
    double index = NAN;
    std::size_t inside_from = 0;
    bool inside = false;
    std::size_t index_inside_from = 0;
    bool index_inside = false;
    for (; r < e.size() && e[r].in_contact; ++r) {
      if (e[r].converged) index = e[r].stiffness_index;
      const bool in_band = std::abs(e[r].stiffness - truth.k) <= 0.05 * truth.k;
      if (in_band && !inside) inside_from = r;
      inside = in_band;
      const bool index_in_band = std::abs(e[r].stiffness_index - true_index) <= 0.05 * true_index;
      if (index_in_band && !index_inside) index_inside_from = r;
      index_inside = index_in_band;
    }
    if (std::isnan(index)) continue;  // not mapped (a bounce never converges)
    out.push_back({phantom.LumpFraction(at.x(), at.y(), phantom.lump_depth()), index / true_index - 1.0,
                   1e-3 * static_cast<double>((inside ? inside_from : r) - i), inside,
                   1e-3 * static_cast<double>((index_inside ? index_inside_from : r) - i), index_inside});
    i = r;
  }
  return out;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

void PlotSettling(const std::vector<Scored>& s, const std::filesystem::path& file) {
  const int w = 700, h = 420, l = 60, r = 20, t = 50, b = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t_max = 0.4;
  auto X = [&](double v) { return l + static_cast<int>((w - l - r) * std::clamp(v / t_max, 0.0, 1.0)); };
  auto Y = [&](double v) { return h - b - static_cast<int>((h - t - b) * v); };
  cv::rectangle(img, {l, t}, {w - r, h - b}, {0, 0, 0}, 1);
  cv::line(img, {X(0.2), t}, {X(0.2), h - b}, {0, 160, 0}, 1);
  for (int i = 0; i <= 4; ++i) {
    char label[16];
    std::snprintf(label, sizeof label, "%.1f", t_max * i / 4);
    cv::putText(img, label, {X(t_max * i / 4) - 10, h - b + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    std::snprintf(label, sizeof label, "%.2f", i / 4.0);
    cv::putText(img, label, {l - 40, Y(i / 4.0) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
  }
  int legend = t + 20;
  for (int lump = 0; lump < 2; ++lump) {
    std::vector<double> v;
    for (const Scored& x : s) {
      if ((x.fraction >= 0.5) == (lump == 1)) v.push_back(x.settled ? x.settled_s : INFINITY);
    }
    std::sort(v.begin(), v.end());
    const cv::Scalar colour = lump ? cv::Scalar(40, 40, 210) : cv::Scalar(60, 160, 60);
    std::vector<cv::Point> pts{{X(0), Y(0)}};
    for (std::size_t i = 0; i < v.size() && std::isfinite(v[i]); ++i) {
      pts.push_back({X(v[i]), Y(static_cast<double>(i) / static_cast<double>(v.size()))});
      pts.push_back({X(v[i]), Y(static_cast<double>(i + 1) / static_cast<double>(v.size()))});
    }
    pts.push_back({X(t_max), pts.back().y});
    cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
    char text[120];
    std::snprintf(text, sizeof text, "%s: %zu palpations, median %.3f s", lump ? "lump" : "soft", v.size(), Median(v));
    cv::putText(img, text, {w - r - 300, Y(0) - 60 + legend - t}, cv::FONT_HERSHEY_SIMPLEX, 0.45, colour);
    legend += 18;
  }
  cv::putText(img, "share of raster palpations whose k stays within 5% of the truth, by time since contact",
              {l - 40, t - 25}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0});
  cv::putText(img, "time since contact (s); green line 0.2 s; initial k 7000 N/m^1.5", {l + 120, h - 12},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0});
  ASSERT_TRUE(cv::imwrite(file.string(), img));
}

TEST_F(TestbedPalpation, RasterPalpationsEndWithinFivePercentOfTheTruthAndSettleWithinATenthOfASecond) {
  const json raster = {{"action", "raster"},       {"corner", {-0.05, -0.028, -0.006}},
                       {"size_m", {0.098, 0.056}}, {"counts", {15, 9}},
                       {"move_speed_mps", 0.12},   {"descend_speed_mps", 0.02},
                       {"max_descent_m", 0.03},    {"depth_m", 0.003},
                       {"indent_time_s", 0.25},    {"hold_s", 0.05},
                       {"lift_time_s", 0.2}};
  json m = TestbedManifest(json::array({raster}), 175.0);
  for (auto& inst : m["instances"]) {
    if (inst["id"] == "hc") inst["config"].update({{"convergence_threshold", 0.005}, {"convergence_window_s", 0.05}});
  }
  auto& d = h_.Create(m);
  auto& tap = h_.Tap(d, "hc", "estimate");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto phantom = rsoi::phantom::Phantom::Load(RSOI_PHANTOM_DIR "/prostate.json");
  const std::vector<Scored> s =
      ScoreRaster(rsoi::testing::Drain<msg::TissueEstimate>(tap), phantom, Eigen::Vector3d(-0.07, -0.06, -0.04));
  ASSERT_GE(s.size(), 130u);
  std::vector<double> soft, lump, soft_t, lump_t;
  int outside = 0;
  for (const Scored& x : s) {
    (x.fraction >= 0.5 ? lump : soft).push_back(std::abs(x.error));
    (x.fraction >= 0.5 ? lump_t : soft_t).push_back(x.settled ? x.settled_s : INFINITY);
    const bool rim = x.fraction > 0.01 && x.fraction < 0.99;
    if (std::abs(x.error) > 0.05) ++outside;
    if (!x.settled || x.settled_s > 0.2) {
      std::printf("  k settled late: lump fraction %.2f, K error %+.4f, k settled %s %.3f s, K %s %.3f s\n", x.fraction,
                  x.error, x.settled ? "at" : "never, contact", x.settled_s, x.index_settled ? "at" : "never, contact",
                  x.index_settled_s);
    }
    // Off the lump's 4 mm blend the tissue under the tool is the tissue at the contact point. On
    // the rim the tool slides about 0.5 mm down the hill's flank during the palpation (the
    // frictionless phantom pushes the impedance-type slave sideways), into softer tissue.
    EXPECT_LE(std::abs(x.error), rim ? 0.15 : 0.05) << "lump fraction " << x.fraction;
  }
  const double soft_max = *std::max_element(soft.begin(), soft.end());
  const double lump_max = *std::max_element(lump.begin(), lump.end());
  std::printf(
      "%zu raster palpations: K error soft median %.4f max %.4f (%zu), lump median %.4f max %.4f (%zu); "
      "%d beyond 5%%; k within 5%% from: soft median %.3f s, lump median %.3f s, max %.3f / %.3f s\n",
      s.size(), Median(soft), soft_max, soft.size(), Median(lump), lump_max, lump.size(), outside, Median(soft_t),
      Median(lump_t), *std::max_element(soft_t.begin(), soft_t.end()), *std::max_element(lump_t.begin(), lump_t.end()));
  EXPECT_LE(Median(soft), 0.01);
  EXPECT_LE(Median(lump), 0.02);
  EXPECT_LE(outside, 4);
  EXPECT_LE(Median(soft_t), 0.1);
  EXPECT_LE(Median(lump_t), 0.1);
  std::size_t late = 0;
  std::size_t index_late = 0;
  for (const Scored& x : s) {
    late += !x.settled || x.settled_s > 0.2 ? 1 : 0;
    index_late += !x.index_settled || x.index_settled_s > 0.2 ? 1 : 0;
  }
  // K: the four rim palpations and the one on the lump's edge from which the tool slides off the
  // lump (K within 5 % only from 0.42 s, just before release). k (N/m^n) also leaves the band for a few soft palpations
  // near 0.25 s, when Gamma2 starts moving n at 2 mm depth (0.01 in n is 4.7 % in k), K staying put.
  EXPECT_LE(index_late, 5u) << "palpations whose K settled later than 0.2 s after contact, or never";
  EXPECT_LE(late, 9u) << "palpations whose k settled later than 0.2 s after contact, or never";
  PlotSettling(s, std::filesystem::path(RSOI_FIGURE_DIR) / "rls_hunt_crossley_raster_settling.png");
}

}  // namespace
}  // namespace rsoi::estimation::testing
