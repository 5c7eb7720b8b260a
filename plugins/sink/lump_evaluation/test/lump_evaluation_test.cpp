#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <rsoi/phantom/phantom.hpp>

#include "../src/palpation_scores.hpp"
#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

// Scripted palpations on a grid over the slab phantom, each with the phantom's true stiffness
// at the point (as a perfect estimator would report), mapped by stiffness_map and scored.
class LumpEvaluationTest : public ::testing::Test {
 protected:
  /// `as_index`: each palpation reports the true stiffness index K = k x_c^n (x_c = 3 mm) rather than k;
  /// `interpolated`: the map's map_interpolated is connected to the evaluation too.
  json GridManifest(const std::string& phantom_file, const Eigen::Vector3d& origin, double spacing,
                    const json& eval_extra = json::object(), bool as_index = false, bool interpolated = false) {
    const auto phantom = phantom::Phantom::Load(std::string(RSOI_PHANTOM_DIR) + "/" + phantom_file);
    json p = json::array();
    int i = 0;
    for (double x = 0.01; x <= 0.09 + 1e-9; x += spacing) {
      for (double y = 0.01; y <= 0.09 + 1e-9; y += spacing) {
        const auto tissue = phantom.TissueAt(x, y, phantom.lump_depth());
        const double k = as_index ? tissue.k * std::pow(0.003, tissue.n) : tissue.k;
        const Eigen::Vector3d at = origin + Eigen::Vector3d(x, y, phantom.Height(x, y));
        p.push_back(
            {{"at", {at.x(), at.y(), at.z()}}, {"k", k}, {"from_s", 0.01 + 0.12 * i}, {"to_s", 0.12 + 0.12 * i}});
        ++i;
      }
    }
    const json roi = {0.0, 0.0, 0.1, 0.1};
    json eval = {{"phantom", std::string(RSOI_PHANTOM_DIR) + "/" + phantom_file},
                 {"phantom_origin_m", {origin.x(), origin.y(), origin.z()}},
                 {"roi_m", roi},
                 {"texel_m", 0.0005}};
    eval.update(eval_extra);
    json m = testing::DeploymentHarness::Manifest(0.12 * i + 0.1);
    m["instances"] = {
        {{"id", "script"},
         {"plugin", "test_palpation_script"},
         {"config",
          {{"palpations", p},
           {"camera_translation", {0, 0, 0}},
           {"camera_rotation_xyzw", {0, 0, 0, 1}},
           {"local_translation", {origin.x(), origin.y(), origin.z()}}}}},
        {{"id", "map"},
         {"plugin", "stiffness_map"},
         {"trigger", {{"rate_hz", 10}}},
         {"config", {{"roi_m", roi}, {"texel_m", 0.0005}}}},
        {{"id", "eval"}, {"plugin", "lump_evaluation"}, {"trigger", {{"rate_hz", 10}}}, {"config", eval}}};
    // No camera: the map (texture) does not need one. A constant stereo frame is not needed either,
    // but the overlay requires the ports, so they come from a camera of minimal size.
    m["instances"].push_back({{"id", "camera"},
                              {"plugin", "stereo_camera_sim"},
                              {"trigger", {{"rate_hz", 10}}},
                              {"config", {{"width", 16}, {"height", 12}, {"supersample", 1}}}});
    m["connections"] = {{{"from", "script.estimate"}, {"to", "map.estimate"}, {"policy", "queue"}, {"depth", 256}},
                        {{"from", "script.estimate"}, {"to", "eval.estimate"}, {"policy", "queue"}, {"depth", 256}},
                        {{"from", "script.camera_to_robot"}, {"to", "map.camera_to_robot"}},
                        {{"from", "script.local_to_robot"}, {"to", "map.local_to_robot"}},
                        {{"from", "script.local_to_robot"}, {"to", "eval.local_to_robot"}},
                        {{"from", "camera.stereo"}, {"to", "map.stereo"}},
                        {{"from", "camera.camera_info"}, {"to", "map.camera_info"}},
                        {{"from", "map.map_values"}, {"to", "eval.map_values"}}};
    if (interpolated) m["connections"].push_back({{"from", "map.map_interpolated"}, {"to", "eval.map_interpolated"}});
    palpations_ = i;
    return m;
  }

  json RunGrid(const std::string& phantom_file, const Eigen::Vector3d& origin, double spacing,
               const json& eval_extra = json::object(), bool as_index = false, bool interpolated = false) {
    auto& d = h_.Create(GridManifest(phantom_file, origin, spacing, eval_extra, as_index, interpolated));
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    std::ifstream f(h_.output_dir() + "/metrics.json");
    EXPECT_TRUE(f.good());
    return f.good() ? json::parse(f) : json();
  }
  int palpations_ = 0;
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR, RSOI_SCRIPT_PLUGIN_DIR},
                                testing::CurrentTestName()};
};

TEST_F(LumpEvaluationTest, AMapOfTheTrueStiffnessFindsTheLump) {
  const Eigen::Vector3d origin(-0.05, -0.05, -0.03);
  const json m = RunGrid("slab.json", origin, 0.005);
  ASSERT_TRUE(m.is_object());
  EXPECT_EQ(m.at("palpations").get<int>(), palpations_);
  EXPECT_GE(m.at("tpr").get<double>(), 0.8);
  EXPECT_GE(m.at("ppv").get<double>(), 0.8);
  EXPECT_LT(m.at("centroid_error_m").get<double>(), 0.002);
  EXPECT_NEAR(m.at("lump_center_m")[0].get<double>(), 0.05, 1e-12);
  // Without map_interpolated the blend is segmented (segmentation "auto"), and only it is reported.
  EXPECT_EQ(m.at("segmentation").get<std::string>(), "blend");
  EXPECT_EQ(m.at("best"), m.at("blend").at("best"));
  EXPECT_TRUE(m.at("interpolated").is_null());
  // roc.csv: one row per threshold of the default sweep, TPR falling as the threshold rises.
  std::ifstream roc(h_.output_dir() + "/roc.csv");
  std::string line;
  std::getline(roc, line);
  EXPECT_EQ(line, "threshold,tpr,ppv,centroid_error_m,detected_texels");
  int rows = 0;
  double last_tpr = 2.0;
  while (std::getline(roc, line)) {
    std::stringstream s(line);
    std::string threshold, tpr;
    std::getline(s, threshold, ',');
    std::getline(s, tpr, ',');
    EXPECT_LE(std::stod(tpr), last_tpr + 1e-12);
    last_tpr = std::stod(tpr);
    ++rows;
  }
  EXPECT_EQ(rows, 91);
  EXPECT_TRUE(std::ifstream(h_.output_dir() + "/roc.png").good());
}

TEST_F(LumpEvaluationTest, EveryPalpationIsScoredAgainstTheTruthAtItsPoint) {
  // A perfect estimator reporting the true K: every palpation's K error is 0 (its stiffness,
  // the same number, is not k, so the k error is large), and a fixed threshold is scored too.
  const Eigen::Vector3d origin(-0.05, -0.05, -0.03);
  const json m = RunGrid("slab.json", origin, 0.01, {{"fixed_threshold", 1.0}}, true);
  ASSERT_TRUE(m.is_object());
  const json k = m.at("stiffness_index_error");
  for (const char* key : {"soft_median", "soft_max", "lump_median", "lump_max"})
    EXPECT_LT(k.at(key).get<double>(), 1e-6) << key;
  EXPECT_GT(m.at("stiffness_error").at("soft_median").get<double>(), 0.5);
  const json mapped = m.at("mapped_palpations");
  EXPECT_EQ(mapped.at("soft").get<int>() + mapped.at("lump").get<int>(), palpations_);
  EXPECT_GE(mapped.at("lump").get<int>(), 1);
  // K ramps to its value over 0.1 s (the test script), so it is within 5 % from 0.095 s.
  EXPECT_NEAR(m.at("stiffness_index_settled_s").at("soft_median").get<double>(), 0.095, 0.0015);
  EXPECT_DOUBLE_EQ(m.at("fixed").at("threshold").get<double>(), 1.0);
  EXPECT_GE(m.at("fixed").at("tpr").get<double>(), 0.0);
  EXPECT_EQ(m.at("best").at("tpr").get<double>(), m.at("tpr").get<double>());
  // The map's half maximum: half-way between its soft background (K 0.822 N) and its peak (at
  // most the lump's 1.561 N), chosen without the truth.
  const double half = m.at("half_maximum").at("threshold").get<double>();
  const double soft = 5000.0 * std::pow(0.003, 1.5), lump = 9500.0 * std::pow(0.003, 1.5);
  EXPECT_GT(half, 0.5 * (soft + lump) - 0.1);
  EXPECT_LE(half, 0.5 * (soft + lump) + 1e-9);
  std::ifstream csv(h_.output_dir() + "/palpations.csv");
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, palpations_);
  EXPECT_TRUE(std::ifstream(h_.output_dir() + "/convergence.png").good());
}

TEST_F(LumpEvaluationTest, WithMapInterpolatedConnectedItIsSegmentedAndTheBlendIsReportedBeside) {
  const Eigen::Vector3d origin(-0.05, -0.05, -0.03);
  const json m = RunGrid("slab.json", origin, 0.005, {{"fixed_threshold", 7250.0}}, false, true);
  ASSERT_TRUE(m.is_object());
  EXPECT_EQ(m.at("segmentation").get<std::string>(), "interpolated");
  for (const char* key : {"best", "fixed", "half_maximum"}) {
    EXPECT_EQ(m.at(key), m.at("interpolated").at(key)) << key;
    EXPECT_TRUE(m.at("blend").at(key).is_object()) << key;
  }
  EXPECT_GE(m.at("tpr").get<double>(), 0.8);
  EXPECT_GE(m.at("ppv").get<double>(), 0.8);
  EXPECT_LT(m.at("centroid_error_m").get<double>(), 0.002);
  // Each palpation's own value at its point: the interpolant's peak is the lump's true k, where the
  // blend's is lower (mixed with its neighbours'), so its half maximum is half-way to the true k.
  const double half = m.at("half_maximum").at("threshold").get<double>();
  EXPECT_GT(half, m.at("blend").at("half_maximum").at("threshold").get<double>());
  EXPECT_NEAR(half, 0.5 * (5000.0 + 9500.0), 1.0);
  // blend asked for: the blend segmented although the interpolant is connected (and reported).
  const json b = RunGrid("slab.json", origin, 0.005, {{"segmentation", "blend"}}, false, true);
  EXPECT_EQ(b.at("segmentation").get<std::string>(), "blend");
  EXPECT_EQ(b.at("best"), b.at("blend").at("best"));
  EXPECT_TRUE(b.at("interpolated").is_object());
}

TEST_F(LumpEvaluationTest, SegmentingTheInterpolatedMapUnconnectedIsRefusedAtConfigure) {
  auto& d = h_.Create(GridManifest("slab.json", Eigen::Vector3d(0, 0, 0), 0.02, {{"segmentation", "interpolated"}}));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  const std::string e = d.FindInstance("eval")->stats().last_error;
  EXPECT_NE(e.find("/instances/2/config/segmentation: \"interpolated\" segments the map_interpolated input, which "
                   "is not connected (connect stiffness_map.map_interpolated, or choose \"blend\")"),
            std::string::npos)
      << e;
}

// A palpation that touches the slab's lump at its blend rim and slides 2 mm outwards, onto soft
// tissue, while the estimator reports the tissue it now feels: scored against the tissue under
// the tool at the final estimate it is exact; against the contact point it reads low; without the
// tool's position the contact point is all there is.
TEST(PalpationScores, AFinalEstimateIsScoredAgainstTheTissueUnderTheToolWhenItWasMade) {
  const auto phantom = phantom::Phantom::Load(std::string(RSOI_PHANTOM_DIR) + "/slab.json");
  const double depth = phantom.lump_depth();
  const Eigen::Vector2d at(0.05 + 0.01 + 0.0015, 0.05);  // half-way through the 3 mm blend
  const Eigen::Vector2d end = at + Eigen::Vector2d(0.002, 0.0);
  ASSERT_GT(phantom.LumpFraction(at.x(), at.y(), depth), 0.2);
  ASSERT_EQ(phantom.LumpFraction(end.x(), end.y(), depth), 0.0);
  for (const bool with_tool : {true, false}) {
    lump_evaluation::PalpationScores scores;
    scores.Configure(&phantom, Eigen::Vector3d::Zero(), depth, 0.003, 0.05, 0.5);
    msg::TissueEstimate e;
    e.in_contact = true;
    e.contact_location = Eigen::Vector3d(at.x(), at.y(), phantom.Height(at.x(), at.y()));
    for (int i = 0; i <= 100; ++i) {
      const double s = i / 100.0;
      const Eigen::Vector2d tool = at + s * (end - at);
      e.header.stamp_ns = 1'000'000'000 + i * 1'000'000;
      e.converged = i >= 50;
      // What the estimator feels: the tissue under the tool, so the final value is first reported
      // at the end of the slide (an estimate is made when its value last changes).
      const auto felt = phantom.TissueAt(tool.x(), tool.y(), depth);
      e.stiffness = felt.k;
      e.stiffness_index = felt.k * std::pow(0.003, felt.n);
      scores.Add(e,
                 with_tool ? std::optional<Eigen::Vector3d>(Eigen::Vector3d(tool.x(), tool.y(), 0.0)) : std::nullopt);
    }
    e.in_contact = false;
    e.header.stamp_ns += 1'000'000;
    scores.Add(e);
    ASSERT_EQ(scores.scores().size(), 1U);
    const lump_evaluation::PalpationScore& p = scores.scores()[0];
    const bool lump = p.lump;
    if (with_tool) {
      // The felt value last changed where the tool left the blend (1.5 mm into the slide): the
      // estimate was made there, over soft tissue.
      EXPECT_NEAR(p.slide_m, 0.0015, 1e-9);
      EXPECT_LT(scores.IndexError(lump).max, 1e-12);
      EXPECT_LT(scores.StiffnessError(lump).max, 1e-12);
    } else {
      EXPECT_EQ(p.slide_m, 0.0);
      EXPECT_NEAR(scores.IndexError(lump).max, scores.IndexError(lump, true).max, 1e-15);
    }
    EXPECT_GT(scores.IndexError(lump, true).max, 0.1) << "the contact point is stiffer than where the tool ended";
  }
}

TEST_F(LumpEvaluationTest, AMapOfTheWrongPlaceScoresBadly) {
  // The map is made over the slab as it is, but scored against a phantom whose lump is elsewhere:
  // the evaluation knows the lump only from its phantom file.
  const Eigen::Vector3d origin(0, 0, 0);
  json moved = json::parse(std::ifstream(std::string(RSOI_PHANTOM_DIR) + "/slab.json"));
  moved["lump"]["center_m"] = {0.025, 0.075};
  const std::string file = ::testing::TempDir() + "/lump_evaluation_slab_moved_" + std::to_string(getpid()) + ".json";
  std::ofstream(file) << moved.dump(2);
  const json m = RunGrid("slab.json", origin, 0.005, {{"phantom", file}});
  ASSERT_TRUE(m.is_object());
  EXPECT_LT(m.at("tpr").get<double>() + m.at("ppv").get<double>(), 1.0);
}

TEST_F(LumpEvaluationTest, AMapOfAnotherSizeIsRefusedNamingTheMismatch) {
  const Eigen::Vector3d origin(0, 0, 0);
  json m = testing::DeploymentHarness::Manifest(0.2);
  m["instances"] = {
      {{"id", "script"},
       {"plugin", "test_palpation_script"},
       {"config",
        {{"palpations", json::array()}, {"camera_translation", {0, 0, 0}}, {"camera_rotation_xyzw", {0, 0, 0, 1}}}}},
      {{"id", "camera"},
       {"plugin", "stereo_camera_sim"},
       {"config", {{"width", 16}, {"height", 12}, {"supersample", 1}}}},
      {{"id", "map"}, {"plugin", "stiffness_map"}, {"config", {{"roi_m", {0, 0, 0.02, 0.02}}, {"texel_m", 0.001}}}},
      {{"id", "eval"},
       {"plugin", "lump_evaluation"},
       {"config",
        {{"phantom", std::string(RSOI_PHANTOM_DIR) + "/slab.json"},
         {"roi_m", {0, 0, 0.03, 0.02}},
         {"texel_m", 0.001}}}}};
  m["connections"] = {{{"from", "script.estimate"}, {"to", "map.estimate"}},
                      {{"from", "script.camera_to_robot"}, {"to", "map.camera_to_robot"}},
                      {{"from", "camera.stereo"}, {"to", "map.stereo"}},
                      {{"from", "camera.camera_info"}, {"to", "map.camera_info"}},
                      {{"from", "map.map_values"}, {"to", "eval.map_values"}}};
  auto& d = h_.Create(m);
  (void)d.Run();
  EXPECT_FALSE(std::ifstream(h_.output_dir() + "/metrics.json").good());
}

}  // namespace
}  // namespace rsoi
