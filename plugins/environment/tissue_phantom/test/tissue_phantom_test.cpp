#include <cmath>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/phantom/phantom.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

// The slab (manifests/phantoms/slab.json) at the robot origin: top surface z = 0.02 m, soft at
// (0.02, 0.02), lump under (0.05, 0.05); k = 5000 / 9500 N/m^1.5, lambda = 5e4 / 9.5e4, n = 1.5.
constexpr double kTop = 0.02;
const json kSlab = {{"phantom", "phantoms/slab.json"}};

class TissuePhantomTest : public ::testing::Test {
 protected:
  // One parked mock robot + one tissue_phantom per tip position; the last wrench of each.
  std::vector<msg::Wrench> ParkedForces(const std::vector<Eigen::Vector3d>& tips, const json& config = kSlab) {
    json m = testing::DeploymentHarness::Manifest(0.01);
    m["instances"] = json::array();
    m["connections"] = json::array();
    for (std::size_t i = 0; i < tips.size(); ++i) {
      const std::string a = "arm" + std::to_string(i);
      const std::string t = "tissue" + std::to_string(i);
      m["instances"].push_back({{"id", a},
                                {"plugin", "mock_robot"},
                                {"config", {{"initial_position", {tips[i].x(), tips[i].y(), tips[i].z()}}}}});
      m["instances"].push_back({{"id", t}, {"plugin", "tissue_phantom"}, {"config", config}});
      m["connections"].push_back({{"from", a + ".measured_cp"}, {"to", t + ".tool_pose"}});
      m["connections"].push_back({{"from", a + ".measured_cv"}, {"to", t + ".tool_twist"}});
    }
    auto& d = h_.Create(m);
    std::vector<framework::IntraChannel*> taps;
    for (std::size_t i = 0; i < tips.size(); ++i) taps.push_back(&h_.Tap(d, "tissue" + std::to_string(i), "wrench"));
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    std::vector<msg::Wrench> last;
    for (auto* tap : taps) last.push_back(testing::Drain<msg::Wrench>(*tap).back());
    return last;
  }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(TissuePhantomTest, ForceFollowsHuntCrossleyAtKnownIndentations) {
  const std::vector<double> depths = {0.0005, 0.001, 0.002, 0.004};
  std::vector<Eigen::Vector3d> tips;
  for (double x : depths) tips.emplace_back(0.02, 0.02, kTop - x);
  const auto w = ParkedForces(tips);
  for (std::size_t i = 0; i < depths.size(); ++i) {
    EXPECT_NEAR(w[i].force.z(), 5000.0 * std::pow(depths[i], 1.5), 1e-9) << depths[i];
    EXPECT_EQ(w[i].force.x(), 0.0);
    EXPECT_EQ(w[i].force.y(), 0.0);
    EXPECT_EQ(w[i].header.frame_id, "robot");
  }
  EXPECT_NEAR(w[2].force.z(), 0.4472, 1e-4);  // 2 mm into soft silicone
}

TEST_F(TissuePhantomTest, ZeroOutOfContact) {
  const auto w = ParkedForces({{0.02, 0.02, kTop + 0.001}, {0.12, 0.02, 0.01}, {0.02, 0.02, kTop}});
  for (const auto& f : w) EXPECT_EQ(f.force, Eigen::Vector3d::Zero());
}

TEST_F(TissuePhantomTest, LargerOverTheLumpForTheSameIndentation) {
  const auto w = ParkedForces({{0.02, 0.02, kTop - 0.002}, {0.05, 0.05, kTop - 0.002}});
  EXPECT_NEAR(w[1].force.z(), 9500.0 * std::pow(0.002, 1.5), 1e-9);
  EXPECT_GT(w[1].force.z(), 1.8 * w[0].force.z());
}

TEST_F(TissuePhantomTest, OriginMovesThePhantomInTheRobotFrame) {
  json cfg = kSlab;
  cfg["origin_m"] = {0.1, 0.0, -0.02};
  const auto w = ParkedForces({{0.12, 0.02, -0.002}, {0.02, 0.02, kTop - 0.002}}, cfg);
  EXPECT_NEAR(w[0].force.z(), 5000.0 * std::pow(0.002, 1.5), 1e-9);
  EXPECT_EQ(w[1].force, Eigen::Vector3d::Zero());
}

TEST_F(TissuePhantomTest, OnTheProstateTheForceIsAlongTheOutwardNormal) {
  const auto p = phantom::Phantom::Load(std::string(RSOI_PHANTOM_DIR) + "/prostate.json");
  const double x = 0.05;
  const double y = 0.04;
  const auto w = ParkedForces({{x, y, p.Height(x, y) - 0.002}}, {{"phantom", "phantoms/prostate.json"}});
  const Eigen::Vector3d n = p.Normal(x, y);
  EXPECT_LT(n.z(), 0.999);  // a slope, not the flat top
  EXPECT_NEAR(w[0].force.normalized().dot(n), 1.0, 1e-12);
  EXPECT_NEAR(w[0].force.norm(), 5000.0 * std::pow(0.002 * n.z(), 1.5), 1e-9);
}

TEST_F(TissuePhantomTest, DampingMatchesTheLawWhilePressingAndNeverPulls) {
  // A target mock robot parked 5 mm into the slab; the arm follows it from above and back out
  // is never commanded, so the arm presses in with decaying speed.
  json m = testing::DeploymentHarness::Manifest(0.2);
  m["instances"] = {
      {{"id", "cmd"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", {0.02, 0.02, kTop - 0.005}}}}},
      {{"id", "arm"},
       {"plugin", "mock_robot"},
       {"config", {{"initial_position", {0.02, 0.02, kTop + 0.002}}, {"time_constant_s", 0.05}}}},
      {{"id", "tissue"}, {"plugin", "tissue_phantom"}, {"config", kSlab}}};
  m["connections"] = {{{"from", "cmd.measured_cp"}, {"to", "arm.servo_cp"}},
                      {{"from", "arm.measured_cp"}, {"to", "tissue.tool_pose"}},
                      {{"from", "arm.measured_cv"}, {"to", "tissue.tool_twist"}}};
  auto& d = h_.Create(m);
  auto& cp = h_.Tap(d, "arm", "measured_cp");
  auto& cv = h_.Tap(d, "arm", "measured_cv");
  auto& wr = h_.Tap(d, "tissue", "wrench");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto poses = testing::Drain<msg::Pose>(cp);
  const auto twists = testing::Drain<msg::Twist>(cv);
  const auto forces = testing::Drain<msg::Wrench>(wr);
  ASSERT_EQ(forces.size(), poses.size());
  int pressing = 0;
  for (std::size_t i = 0; i < forces.size(); ++i) {
    const double x = std::max(0.0, kTop - poses[i].position.z());
    const double xdot = -twists[i].linear.z();
    const double expected = std::max(0.0, (5000.0 + 50000.0 * xdot) * std::pow(x, 1.5));
    EXPECT_NEAR(forces[i].force.z(), expected, 1e-9) << i;
    EXPECT_GE(forces[i].force.z(), 0.0);
    pressing += x > 0 && xdot > 0 ? 1 : 0;
  }
  EXPECT_GT(pressing, 50);
}

TEST_F(TissuePhantomTest, StalePoseGivesZeroForceAndNoContact) {
  json m = testing::DeploymentHarness::Manifest(0.1);
  m["instances"] = {
      {{"id", "arm"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", {0.02, 0.02, kTop - 0.002}}}}},
      {{"id", "tissue"}, {"plugin", "tissue_phantom"}, {"config", kSlab}}};
  m["connections"] = {{{"from", "arm.measured_cp"}, {"to", "tissue.tool_pose"}, {"max_age", 0.005}}};
  m["modes"] = {{"initial", "on"},
                {"sets", {{"on", {"arm"}}, {"off", json::array()}}},
                {"schedule", {{{"at", 0.05}, {"mode", "off"}}}}};
  auto& d = h_.Create(m);
  auto& wr = h_.Tap(d, "tissue", "wrench");
  auto& ct = h_.Tap(d, "tissue", "contact");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto forces = testing::Drain<msg::Wrench>(wr);
  const auto contacts = testing::Drain<msg::ContactEvent>(ct);
  ASSERT_EQ(forces.size(), 100u);
  EXPECT_GT(forces[40].force.z(), 0.4);
  EXPECT_TRUE(contacts[40].in_contact);
  EXPECT_EQ(contacts[40].location, Eigen::Vector3d(0.02, 0.02, kTop - 0.002));
  EXPECT_EQ(forces[99].force, Eigen::Vector3d::Zero());
  EXPECT_FALSE(contacts[99].in_contact);
}

}  // namespace
}  // namespace rsoi
