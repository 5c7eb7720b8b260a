#include <cmath>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

// The camera simulator's default look-at pose (its README): eye, target, up in the phantom
// frame, which is the robot frame here (phantom_origin_m = 0). Optical axes: x right, y down, z forward.
Eigen::Isometry3d DefaultCameraPose() {
  const Eigen::Vector3d eye(0.07, -0.34, 0.5);
  const Eigen::Vector3d target(0.07, 0.06, 0.015);
  const Eigen::Vector3d f = (target - eye).normalized();
  const Eigen::Vector3d x = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = f.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = f;
  pose.translation() = eye;
  return pose;
}

cv::Mat View(const msg::Image& im) {
  return cv::Mat(static_cast<int>(im.height), static_cast<int>(im.width), CV_8UC3,
                 const_cast<std::uint8_t*>(im.data->data()), im.stride);
}

class StiffnessMapTest : public ::testing::Test {
 protected:
  struct Out {
    std::map<std::uint64_t, msg::StereoImage> stereo;
    std::map<std::uint64_t, msg::Image> left;
    std::map<std::uint64_t, msg::Image> right;
    std::vector<msg::Image> values;
    msg::CameraInfo info;
  };

  // camera (320 x 192, no noise) + scripted palpations + the overlay; optionally the tool drawn at `tool`.
  Out Run(const json& palpations, const json& overlay_config, double duration, const json& tool = nullptr) {
    json m = testing::DeploymentHarness::Manifest(duration);
    const Eigen::Isometry3d cam = DefaultCameraPose();
    const Eigen::Quaterniond q(cam.rotation());
    m["instances"] = {{{"id", "camera"},
                       {"plugin", "stereo_camera_sim"},
                       {"config", {{"width", 320}, {"height", 192}, {"noise_std", 0.0}, {"supersample", 1}}}},
                      {{"id", "script"},
                       {"plugin", "test_palpation_script"},
                       {"config",
                        {{"palpations", palpations},
                         {"camera_translation", {cam.translation().x(), cam.translation().y(), cam.translation().z()}},
                         {"camera_rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}}}}},
                      {{"id", "overlay"}, {"plugin", "stiffness_map"}, {"config", overlay_config}}};
    m["connections"] = {{{"from", "script.estimate"}, {"to", "overlay.estimate"}, {"policy", "queue"}, {"depth", 128}},
                        {{"from", "camera.stereo"}, {"to", "overlay.stereo"}},
                        {{"from", "camera.camera_info"}, {"to", "overlay.camera_info"}},
                        {{"from", "script.camera_to_robot"}, {"to", "overlay.camera_to_robot"}},
                        {{"from", "script.local_to_robot"}, {"to", "overlay.local_to_robot"}}};
    if (!tool.is_null()) {
      m["instances"].push_back({{"id", "arm"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", tool}}}});
      m["connections"].push_back({{"from", "arm.measured_cp"}, {"to", "camera.tool_pose"}});
    }
    auto& d = h_.Create(m);
    auto& st = h_.Tap(d, "camera", "stereo");
    auto& ci = h_.Tap(d, "camera", "camera_info");
    auto& l = h_.Tap(d, "overlay", "overlay_left");
    auto& r = h_.Tap(d, "overlay", "overlay_right");
    auto& v = h_.Tap(d, "overlay", "map_values");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    Out out;
    for (auto& s : testing::Drain<msg::StereoImage>(st)) out.stereo[s.header.seq] = s;
    for (auto& s : testing::Drain<msg::Image>(l)) out.left[s.header.seq] = s;
    for (auto& s : testing::Drain<msg::Image>(r)) out.right[s.header.seq] = s;
    out.values = testing::Drain<msg::Image>(v);
    const auto infos = testing::Drain<msg::CameraInfo>(ci);
    if (!infos.empty()) out.info = infos.back();
    return out;
  }

  static json Palpation(const Eigen::Vector3d& at, double k, double from, double to, double converged_after = 0.0) {
    return {{"at", {at.x(), at.y(), at.z()}},
            {"k", k},
            {"from_s", from},
            {"to_s", to},
            {"converged_after_s", converged_after}};
  }

  // Centroid of the pixels where `a` and `b` differ, and their count.
  static std::pair<Eigen::Vector2d, int> Changed(const cv::Mat& a, const cv::Mat& b) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int n = 0;
    for (int y = 0; y < a.rows; ++y) {
      for (int x = 0; x < a.cols; ++x) {
        if (a.at<cv::Vec3b>(y, x) != b.at<cv::Vec3b>(y, x)) {
          sum += Eigen::Vector2d(x, y);
          ++n;
        }
      }
    }
    return {n > 0 ? Eigen::Vector2d(sum / n) : Eigen::Vector2d::Zero(), n};
  }

  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR, RSOI_SCRIPT_PLUGIN_DIR},
                                testing::CurrentTestName()};
  const json no_bar_ = {{"colour_bar", false}, {"roi_m", {0.0, 0.0, 0.14, 0.12}}, {"texel_m", 0.001}};
};

TEST_F(StiffnessMapTest, APalpationIsDrawnWhereTheCameraSeesTheTipInBothImages) {
  // The camera draws the tool sphere at P; a palpation at P must centre its circle on it.
  const Eigen::Vector3d p(0.05, 0.07, 0.045);  // the sphere (r 5 mm) clear of the surface
  const Out out = Run(json::array({Palpation(p, 9500, 0.02, 0.5)}), no_bar_, 0.3, {p.x(), p.y(), p.z()});
  ASSERT_FALSE(out.left.empty());
  const auto& [seq, left] = *out.left.rbegin();
  ASSERT_TRUE(out.stereo.count(seq));
  const msg::StereoImage& s = out.stereo.at(seq);
  for (bool right : {false, true}) {
    const cv::Mat video = View(right ? s.right : s.left);
    const cv::Mat over = View(right ? out.right.at(seq) : left);
    // The tool sphere: the grey pixels (camera's tool_rgb is 0.75, 0.75, 0.78).
    // Where the pinhole model puts it, from the published CameraInfo.
    const Eigen::Vector3d c = DefaultCameraPose().inverse() * p;
    const double fx = out.info.k[0];
    const double u = fx * (c.x() - (right ? out.info.baseline_m : 0.0)) / c.z() + out.info.k[2];
    const double v = out.info.k[4] * c.y() / c.z() + out.info.k[5];
    Eigen::Vector2d tool = Eigen::Vector2d::Zero();
    int n_tool = 0;
    for (int y = std::max(0, static_cast<int>(v) - 20); y < std::min(video.rows, static_cast<int>(v) + 20); ++y) {
      for (int x = std::max(0, static_cast<int>(u) - 20); x < std::min(video.cols, static_cast<int>(u) + 20); ++x) {
        const cv::Vec3b px = video.at<cv::Vec3b>(y, x);
        const int chroma = std::max({px[0], px[1], px[2]}) - std::min({px[0], px[1], px[2]});
        if (chroma <= 12 && px[2] > 25) {
          tool += Eigen::Vector2d(x, y);
          ++n_tool;
        }
      }
    }
    ASSERT_GT(n_tool, 10) << "right " << right;
    tool /= n_tool;
    const auto [circle, n_changed] = Changed(video, over);
    ASSERT_GT(n_changed, n_tool) << "right " << right;
    EXPECT_LT((circle - tool).norm(), 0.75)
        << "right " << right << ": circle at " << circle.transpose() << ", tool at " << tool.transpose();
    EXPECT_LT((circle - Eigen::Vector2d(u, v)).norm(), 0.75) << "right " << right;
  }
}

TEST_F(StiffnessMapTest, PixelsOutsideEveryCircleStayExactlyTheCameraImage) {
  const Out out =
      Run(json::array({Palpation({0.03, 0.06, 0.02}, 5000, 0.02, 0.2), Palpation({0.1, 0.06, 0.02}, 9500, 0.25, 0.4)}),
          no_bar_, 0.5);
  const auto& [seq, left] = *out.left.rbegin();
  const cv::Mat video = View(out.stereo.at(seq).left);
  const cv::Mat over = View(left);
  const auto [centre, n] = Changed(video, over);
  // Two circles of radius ~ f r / Z = 240 * 0.005 / 0.6 = 2 px at the rim: each reaches only a
  // few pixels; everything else is byte-identical.
  EXPECT_GT(n, 20);
  EXPECT_LT(n, 600);
  // The first palpation is green and the second red: hue from stiffness.
  const Eigen::Vector3d a = DefaultCameraPose().inverse() * Eigen::Vector3d(0.03, 0.06, 0.02);
  const Eigen::Vector3d b = DefaultCameraPose().inverse() * Eigen::Vector3d(0.1, 0.06, 0.02);
  auto px = [&](const Eigen::Vector3d& c) {
    return cv::Point(static_cast<int>(std::lround(out.info.k[0] * c.x() / c.z() + out.info.k[2])),
                     static_cast<int>(std::lround(out.info.k[4] * c.y() / c.z() + out.info.k[5])));
  };
  const cv::Vec3b ga = over.at<cv::Vec3b>(px(a));
  const cv::Vec3b va = video.at<cv::Vec3b>(px(a));
  const cv::Vec3b gb = over.at<cv::Vec3b>(px(b));
  const cv::Vec3b vb = video.at<cv::Vec3b>(px(b));
  EXPECT_GT(ga[1] - va[1] / 2, ga[0] - va[0] / 2);  // the colour added is green
  EXPECT_GT(gb[0] - vb[0] / 2, gb[1] - vb[1] / 2);  // red
}

TEST_F(StiffnessMapTest, TheMapTexelsHoldTheBlendedStiffnessAtThePalpatedPoint) {
  // The script's location is constant (an estimator fixing it at contact); the estimate climbs
  // to k over 0.1 s and the map keeps the last value before release.
  const Out out = Run(json::array({Palpation({0.02, 0.03, 0.02}, 8000, 0.02, 0.3)}), no_bar_, 0.4);
  ASSERT_FALSE(out.values.empty());
  const msg::Image& v = out.values.back();
  ASSERT_EQ(v.encoding, "32FC2");
  EXPECT_EQ(v.width, 140u);
  EXPECT_EQ(v.height, 120u);
  const cv::Mat m(static_cast<int>(v.height), static_cast<int>(v.width), CV_32FC2,
                  const_cast<std::uint8_t*>(v.data->data()), v.stride);
  const cv::Vec2f centre = m.at<cv::Vec2f>(30, 20);  // texel (20, 30) is centred at (0.0205, 0.0305)
  EXPECT_NEAR(centre[0], 8000.0f, 1.0f);
  EXPECT_GT(centre[1], 0.95f);
  // 5 mm away (the disc rim) the saturation is 1/2.
  EXPECT_NEAR(m.at<cv::Vec2f>(30, 25)[1], std::exp(-std::log(2.0) * (5.5 * 5.5 + 0.25) / 25.0), 1e-4);
  EXPECT_EQ(m.at<cv::Vec2f>(100, 100)[1], 0.0f);
  EXPECT_EQ(m.at<cv::Vec2f>(100, 100)[0], 0.0f);
}

TEST_F(StiffnessMapTest, APalpationIsPaintedWhereItsLastPaintedEstimateSaysItWasMeasured) {
  // An estimator reporting where it measured (rls_hunt_crossley's location "measured") moves the
  // location during the palpation; the map paints the final estimate there, not at the contact.
  json p = Palpation({0.02, 0.03, 0.02}, 8000, 0.02, 0.3);
  p["moved_to"] = {0.03, 0.03, 0.02};
  const Out out = Run(json::array({p}), no_bar_, 0.4);
  const msg::Image& v = out.values.back();
  const cv::Mat m(static_cast<int>(v.height), static_cast<int>(v.width), CV_32FC2,
                  const_cast<std::uint8_t*>(v.data->data()), v.stride);
  EXPECT_GT(m.at<cv::Vec2f>(30, 30)[1], 0.95f);  // texel (30, 30) at (0.0305, 0.0305)
  EXPECT_NEAR(m.at<cv::Vec2f>(30, 30)[0], 8000.0f, 1.0f);
  EXPECT_LT(m.at<cv::Vec2f>(30, 20)[1], 0.3f);  // 10 mm away: the contact point is not painted
}

TEST_F(StiffnessMapTest, WaitingForConvergenceDropsAPalpationThatNeverConverged) {
  json cfg = no_bar_;
  cfg["wait_for_converged"] = true;
  const Out out = Run(json::array({Palpation({0.02, 0.03, 0.02}, 8000, 0.02, 0.2, 1.0),
                                   Palpation({0.08, 0.03, 0.02}, 8000, 0.25, 0.45, 0.05)}),
                      cfg, 0.5);
  const msg::Image& v = out.values.back();
  const cv::Mat m(static_cast<int>(v.height), static_cast<int>(v.width), CV_32FC2,
                  const_cast<std::uint8_t*>(v.data->data()), v.stride);
  EXPECT_EQ(m.at<cv::Vec2f>(30, 20)[1], 0.0f);   // never converged: not painted
  EXPECT_GT(m.at<cv::Vec2f>(30, 80)[1], 0.95f);  // converged after 50 ms: painted
}

TEST_F(StiffnessMapTest, WithoutPalpationsTheVideoPassesThroughUnchanged) {
  const Out out = Run(json::array(), no_bar_, 0.2);
  ASSERT_GE(out.left.size(), 5u);
  for (const auto& [seq, im] : out.left) EXPECT_EQ(Changed(View(out.stereo.at(seq).left), View(im)).second, 0);
}

TEST_F(StiffnessMapTest, WritesAFigureOfTheOverlayWithTheColourBar) {
  json cfg = {{"roi_m", {0.0, 0.0, 0.14, 0.12}}, {"texel_m", 0.001}, {"disc_radius_m", 0.008}};
  json p = json::array();
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 5; ++j) {
      p.push_back(Palpation({0.02 + 0.015 * i, 0.03 + 0.015 * j, 0.02}, 5000 + 4500.0 * i / 6.0,
                            0.01 + 0.11 * (i * 5 + j), 0.11 + 0.11 * (i * 5 + j)));
    }
  }
  const Out out = Run(p, cfg, 4.0);
  const auto& [seq, left] = *out.left.rbegin();
  cv::Mat bgr;
  cv::cvtColor(View(left), bgr, cv::COLOR_RGB2BGR);
  EXPECT_TRUE(cv::imwrite(std::string(RSOI_TEST_OUTPUT_DIR) + "/overlay_grid_left.png", bgr));
}

}  // namespace
}  // namespace rsoi
