// The dissertation's FRVF studies (4.3.4) on our phantom, written as CSV and PNG into this
// test's build directory and printed: R^2 of a slice with and without the position filter; the
// normal angle error without the normal filter, with both filters and with the normal filter
// alone; and the force smoothness of Fig. 4.14 against the number of points.
//
// The cloud: the simulated camera's (stereo_camera_sim's model, 1280 x 768, default pose) rays
// through the phantom, inside the forbidden rectangle x in [0, 0.05], y in [-0.02, 0.02] m of the
// robot frame (the right hill from the centre to near its right limit, like Fig. 4.13), with
// Gaussian depth noise of 0.6 mm along each ray: a block matcher's ~0.2 px disparity noise at
// z ~ 0.6 m, f ~ 985 px, B = 0.12 m (sigma_z = z^2 sigma_d / (f B)).
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "frvf_scene.hpp"
#include "harness.hpp"
#include "rsoi/camera_sim/pinhole.hpp"
#include "rsoi/frvf/fixture.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/phantom/phantom.hpp"

namespace rsoi::frvf {
namespace {

const Eigen::Vector3d kOrigin(-0.07, -0.06, -0.04);  // phantom frame in the robot frame
constexpr double kX0 = 0.0, kX1 = 0.05, kY0 = -0.02, kY1 = 0.02;
constexpr double kDepthNoiseM = 0.0006;

struct Study {
  phantom::Phantom phantom = phantom::Phantom::Load(std::string(RSOI_PHANTOM_DIR) + "/prostate.json");
  std::vector<Eigen::Vector3d> cloud;  // robot frame

  Study() {
    const auto cam = camera_sim::MakePinhole(1280, 768, camera_sim::FocalFromFov(1280, 66.0),
                                             camera_sim::LookAt({0.07, -0.34, 0.5}, {0.07, 0.06, 0.015}, {0, 0, 1}));
    std::mt19937_64 rng(2011);
    std::normal_distribution<double> g(0.0, kDepthNoiseM);
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        const Eigen::Vector3d dir = cam.RayDirection(u, v);
        const auto t = phantom.Intersect(cam.origin(), dir, 5.0);
        if (!t) continue;
        const Eigen::Vector3d p = cam.origin() + *t * dir + kOrigin;
        if (p.x() < kX0 || p.x() > kX1 || p.y() < kY0 || p.y() > kY1) continue;
        cloud.push_back(p + dir * (g(rng) / dir.dot(cam.Axis())));  // noise along the optical axis, moved along the ray
      }
    }
  }
  double TrueZ(double x, double y) const { return phantom.Height(x - kOrigin.x(), y - kOrigin.y()) + kOrigin.z(); }
  Eigen::Vector3d TrueNormal(const Eigen::Vector3d& p) const {
    return phantom.Normal(p.x() - kOrigin.x(), p.y() - kOrigin.y());
  }
};

const Study& TheStudy() {
  static const Study s;
  return s;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

// R^2 between a 6th-order polynomial fit z(x) of the slice |y| < 1.5 mm and the reference curve.
double SliceR2(const Study& s, const std::vector<Eigen::Vector3d>& pts) {
  std::vector<Eigen::Vector3d> slice;
  for (const auto& p : pts) {
    if (std::abs(p.y()) < 0.0015) slice.push_back(p);
  }
  Eigen::MatrixXd a(static_cast<Eigen::Index>(slice.size()), 7);
  Eigen::VectorXd z(static_cast<Eigen::Index>(slice.size()));
  for (std::size_t i = 0; i < slice.size(); ++i) {
    const double x = (slice[i].x() - 0.025) / 0.025;  // scaled for conditioning
    for (int k = 0; k <= 6; ++k) a(static_cast<Eigen::Index>(i), k) = std::pow(x, k);
    z(static_cast<Eigen::Index>(i)) = slice[i].z();
  }
  const Eigen::VectorXd c = a.householderQr().solve(z);
  double ss_res = 0.0, ss_tot = 0.0, mean = 0.0;
  const int n = 200;
  std::vector<double> ref(n), fit(n);
  for (int i = 0; i < n; ++i) {
    const double x = kX0 + (kX1 - kX0) * i / (n - 1.0), xs = (x - 0.025) / 0.025;
    ref[static_cast<std::size_t>(i)] = s.TrueZ(x, 0.0);
    double f = 0.0;
    for (int k = 6; k >= 0; --k) f = f * xs + c(k);
    fit[static_cast<std::size_t>(i)] = f;
    mean += ref[static_cast<std::size_t>(i)] / n;
  }
  for (int i = 0; i < n; ++i) {
    ss_res += std::pow(fit[static_cast<std::size_t>(i)] - ref[static_cast<std::size_t>(i)], 2);
    ss_tot += std::pow(ref[static_cast<std::size_t>(i)] - mean, 2);
  }
  return 1.0 - ss_res / ss_tot;
}

std::pair<double, double> NormalError(const Study& s, const std::vector<Eigen::Vector3d>& pts,
                                      const std::vector<Eigen::Vector3d>& normals) {
  double sum = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double e = AngleDeg(normals[i], s.TrueNormal(pts[i]));
    sum += e;
    worst = std::max(worst, e);
  }
  return {sum / static_cast<double>(pts.size()), worst};
}

void FilterStudy(const Study& s, const std::vector<Eigen::Vector3d>& cloud, const std::string& tag) {
  const auto pts = UniformDownsample(cloud, LeafForCount(cloud, 2316));
  ASSERT_GT(pts.size(), 2000u);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const auto nb = NearestNeighbours(pts, 6);
  const auto filtered = PositionFilter(pts, nb, 0.25, PositionFilterMode::kHeight, up);
  const double r2_raw = SliceR2(s, pts), r2_filtered = SliceR2(s, filtered);
  // What the filter is for: the points' height scatter about the true surface.
  const auto rms_height = [&](const std::vector<Eigen::Vector3d>& p) {
    double sum = 0.0;
    for (const auto& q : p) sum += std::pow(q.z() - s.TrueZ(q.x(), q.y()), 2);
    return std::sqrt(sum / static_cast<double>(p.size()));
  };
  const double rms_raw = rms_height(pts), rms_filtered = rms_height(filtered);

  std::ofstream csv(std::string(RSOI_STUDY_DIR) + "/frvf_filter_study_" + tag + ".csv");
  csv << "points,cloud_points_before_downsampling,depth_noise_m,r2_without_position_filter,r2_with_position_filter,"
         "rms_height_error_without_m,rms_height_error_with_m\n"
      << pts.size() << "," << cloud.size() << "," << (tag == "ray_cast" ? kDepthNoiseM : 0.0) << "," << r2_raw << ","
      << r2_filtered << "," << rms_raw << "," << rms_filtered << "\n";
  csv << "weighting,case,normal_error_deg_mean,normal_error_deg_max\n";
  std::cout << "[" << tag << "] cloud " << cloud.size() << " points, downsampled to " << pts.size() << "\n"
            << "slice R^2: without position filter " << r2_raw << ", with " << r2_filtered
            << " (dissertation 0.9935 / 0.9960); RMS height error " << rms_raw << " m without, " << rms_filtered
            << " m with\n";
  std::map<std::string, std::pair<double, double>> unit;
  for (const bool area : {false, true}) {
    const auto none = NormalError(s, pts, Normals(pts, nb, false, up, area));
    const auto both = NormalError(s, filtered, Normals(filtered, nb, true, up, area));
    const auto normal_only = NormalError(s, pts, Normals(pts, nb, true, up, area));
    const char* w = area ? "area" : "unit";
    for (const auto& [name, e] : {std::pair{"no_normal_filter", none}, std::pair{"position_and_normal_filter", both},
                                  std::pair{"normal_filter_only", normal_only}}) {
      csv << w << "," << name << "," << e.first << "," << e.second << "\n";
      std::cout << "normals (" << w << "-weighted) " << name << ": mean " << e.first << " deg, max " << e.second
                << " deg\n";
    }
    // The dissertation's ordering: both filters < normal filter alone < no filter.
    EXPECT_LT(both.first, normal_only.first) << w;
    EXPECT_LT(normal_only.first, none.first) << w;
  }
  std::cout << "(dissertation: mean/max 25.9/105.7 without, 9.2/42.1 with both, 15.6/50.5 normal filter alone)\n";
  // Plane fits over a radius on the dense cloud (PCL NormalEstimation), at the position-filtered
  // points: the plugin's default (normal_method "plane_fit").
  for (const double radius : {0.003, 0.005, 0.008, 0.012}) {
    const auto e = NormalError(s, filtered, PlaneFitNormals(filtered, cloud, radius, up));
    csv << "plane_fit_r" << radius * 1000.0 << "mm,position_filter_and_plane_fit," << e.first << "," << e.second
        << "\n";
    std::cout << "normals (plane fit, radius " << radius * 1000.0 << " mm on the dense cloud): mean " << e.first
              << " deg, max " << e.second << " deg\n";
    if (radius == 0.005) {
      const auto planes = NormalError(s, filtered, Normals(filtered, nb, true, up, true));
      EXPECT_LT(e.first, planes.first) << "the plane fit beats the normal average filter";
    }
  }
  // The filter halves the height scatter, but the 6th-order fit of a slice already averages the
  // scatter out, so R^2 barely moves (here it drops in the 5th digit: the filter also flattens
  // the hill's top a little). Both must stay close to 1.
  if (tag == "ray_cast") {
    // Zero-mean noise only: the filter halves the height scatter, but the 6th-order fit of a
    // slice already averages the scatter out, so R^2 barely moves (here it drops in the 5th
    // digit: the filter also flattens the hill's top a little).
    EXPECT_LT(rms_filtered, 0.7 * rms_raw);
    EXPECT_GT(r2_raw, 0.99);
    EXPECT_GT(r2_filtered, 0.99);
  } else {
    // Block-matching error is mostly locally correlated (window-sized), not white: the filter
    // removes little of it, yet raises R^2 as in the dissertation.
    EXPECT_LT(rms_filtered, rms_raw);
    EXPECT_GT(r2_filtered, r2_raw);
    EXPECT_GT(r2_raw, 0.9);
  }
}

TEST(FrvfStudy, PositionFilterCutsTheHeightScatterAndTheNormalFilterCutsTheAngleError) {
  FilterStudy(TheStudy(), TheStudy().cloud, "ray_cast");
}

// What the pipeline really sees: stereo_camera_sim (1280 x 768) -> stereo_reconstruction (block
// matching, hole interpolation over the ROI) -> forbidden_region, inside the study's rectangle.
std::vector<Eigen::Vector3d> RunStereo() {
  const Study& s = TheStudy();
  testing::FrvfScene scene;
  scene.width = 1280;
  scene.height = 768;
  const nlohmann::json poly = scene.Polygon(s.phantom, kX0, kX1, kY0, kY1, 8);
  nlohmann::json cam = scene.CameraConfig();
  cam["phantom"] = std::string(RSOI_PHANTOM_DIR) + "/prostate.json";
  cam["seed"] = 7;
  nlohmann::json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {
      {{"id", "cam"}, {"plugin", "stereo_camera_sim"}, {"config", cam}},
      {{"id", "rec"}, {"plugin", "stereo_reconstruction"}, {"config", {{"roi", scene.Roi(poly, 16.0)}}}},
      {{"id", "fr"},
       {"plugin", "forbidden_region"},
       {"config", {{"roi", scene.Roi(poly, 16.0)}, {"polygon", poly}, {"camera_pose", scene.CameraPose()}}}}};
  m["connections"] = {{{"from", "cam.stereo"}, {"to", "rec.stereo"}},
                      {{"from", "cam.camera_info"}, {"to", "rec.camera_info"}},
                      {{"from", "rec.cloud"}, {"to", "fr.cloud"}}};
  testing::DeploymentHarness h({RSOI_PLUGIN_DIR}, "frvf_study_stereo");
  auto& d = h.Create(m);
  auto& tap = h.Tap(d, "fr", "region");
  std::vector<Eigen::Vector3d> cloud;
  if (d.Run() != framework::ExitCode::kOk) return cloud;
  const auto regions = testing::Drain<msg::PointCloud>(tap);
  if (regions.empty()) return cloud;
  for (const auto& p : regions[0].data->xyz) {
    if (p.x() >= kX0 && p.x() <= kX1 && p.y() >= kY0 && p.y() <= kY1) cloud.push_back(p.cast<double>());
  }
  return cloud;
}

const std::vector<Eigen::Vector3d>& StereoCloud() {
  static const std::vector<Eigen::Vector3d> cloud = RunStereo();
  return cloud;
}

TEST(FrvfStudy, OnTheStereoReconstructionThePositionFilterRaisesR2AndTheNormalFilterCutsTheError) {
  ASSERT_GT(StereoCloud().size(), 3000u);
  FilterStudy(TheStudy(), StereoCloud(), "stereo");
}

// Fig. 4.14: a user on the reference curve from x = 0 to 0.05 in 0.5 mm steps (10 mm below the
// wall), several slices y; the mean change of force magnitude and angle per step against N.
void ForceSmoothness(const Study& s, const std::vector<Eigen::Vector3d>& cloud, const std::string& tag) {
  const std::vector<std::size_t> counts = {8, 16, 32, 64, 128, 256, 512, 1024, 2316};
  const std::vector<double> ys = {-0.01, -0.005, 0.0, 0.005, 0.01};
  std::ofstream csv(std::string(RSOI_STUDY_DIR) + "/frvf_force_smoothness_" + tag + ".csv");
  csv << "target_points,points,mean_change_force_n,mean_change_angle_deg\n";
  std::vector<std::array<double, 3>> rows;
  for (const std::size_t n : counts) {
    OfflineParams params;
    params.leaf_m = LeafForCount(cloud, n);
    params.neighbours = std::min<int>(6, static_cast<int>(UniformDownsample(cloud, params.leaf_m).size()) - 1);
    params.area_weighted = true;
    const Fixture fixture(Process(cloud, params), 160.0, 1.0);
    double dmag = 0.0, dang = 0.0;
    int steps = 0;
    for (const double y : ys) {
      Eigen::Vector3d prev = Eigen::Vector3d::Zero();
      std::uint32_t hint = KdTree::kNone;
      for (int i = 0; i <= 100; ++i) {
        const double x = 0.0005 * i;
        const Contact c = fixture.Query(Eigen::Vector3d(x, y, s.TrueZ(x, y)), hint);
        hint = c.closest;
        if (i > 0 && prev.norm() > 0 && c.force.norm() > 0) {
          dmag += std::abs(c.force.norm() - prev.norm());
          dang += AngleDeg(c.force, prev);
          ++steps;
        }
        prev = c.force;
      }
    }
    ASSERT_GT(steps, 400);
    rows.push_back({static_cast<double>(fixture.size()), dmag / steps, dang / steps});
    csv << n << "," << fixture.size() << "," << dmag / steps << "," << dang / steps << "\n";
    std::cout << "[" << tag << "] N = " << fixture.size() << ": mean |d|f|| = " << dmag / steps
              << " N, mean d angle = " << dang / steps << " deg per 0.5 mm step\n";
  }
  // Plot (log N): magnitude on top, angle below, like Fig. 4.14.
  const int w = 800, h = 300;
  cv::Mat img(2 * h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int panel = 0; panel < 2; ++panel) {
    double top = 0.0;
    for (const auto& r : rows) top = std::max(top, r[static_cast<std::size_t>(1 + panel)]);
    const auto px = [&](double n, double v) {
      return cv::Point(static_cast<int>(60 + (w - 90) * std::log10(n) / std::log10(3000.0)),
                       static_cast<int>(panel * h + h - 40 - (h - 80) * v / (1.2 * top)));
    };
    cv::line(img, px(1, 0), px(3000, 0), cv::Scalar(0, 0, 0));
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const cv::Point p = px(rows[i][0], rows[i][static_cast<std::size_t>(1 + panel)]);
      cv::circle(img, p, 4, cv::Scalar(200, 0, 0), -1);
      if (i > 0)
        cv::line(img, px(rows[i - 1][0], rows[i - 1][static_cast<std::size_t>(1 + panel)]), p, cv::Scalar(200, 0, 0),
                 2);
    }
    for (const double n : {10.0, 100.0, 1000.0}) {
      cv::putText(img, std::to_string(static_cast<int>(n)), px(n, 0) + cv::Point(-10, 18), cv::FONT_HERSHEY_SIMPLEX,
                  0.45, cv::Scalar(0, 0, 0));
    }
    const std::string label = panel == 0 ? "mean change of force magnitude per 0.5 mm step, N (max "
                                         : "mean change of force angle per step, deg (max ";
    cv::putText(img, label + std::to_string(top).substr(0, 6) + ")  vs number of points (log)",
                cv::Point(60, panel * h + 25), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  }
  cv::imwrite(std::string(RSOI_STUDY_DIR) + "/frvf_force_smoothness_" + tag + ".png", img);
  // Past the few-point regime the noise of close neighbours dominates: more points, rougher
  // force (the dissertation's reason to downsample 4,632 points to 220).
  EXPECT_GT(rows.back()[2], rows[3][2]);
  EXPECT_GT(rows.back()[1], rows[3][1]);
}

TEST(FrvfStudy, BeyondAFewDozenPointsMorePointsMakeARougherForce) {
  ForceSmoothness(TheStudy(), TheStudy().cloud, "ray_cast");
}

TEST(FrvfStudy, OnTheStereoReconstructionMorePointsMakeARougherForceToo) {
  ASSERT_GT(StereoCloud().size(), 3000u);
  ForceSmoothness(TheStudy(), StereoCloud(), "stereo");
}

}  // namespace
}  // namespace rsoi::frvf
