#include <gtest/gtest.h>

#include <algorithm>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

/// A master arm held at the origin by its internal PD: below z = 0 it pushes up on the hand
/// like a surface (500 N/m), so the operator can feel "contact" there.
json SurfaceRig(double duration, const json& script, const json& extra = json::object()) {
  json m = testing::DeploymentHarness::Manifest(duration);
  json op = {{"script", script}};
  op.update(extra);
  m["instances"] = {{{"id", "op"}, {"plugin", "scripted"}, {"config", op}},
                    {{"id", "master"},
                     {"plugin", "sim_arm"},
                     {"config", {{"mass_kg", 0.075}, {"initial_position", {0.0, 0.0, 0.0}}}}},
                    {{"id", "anchor"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", {0.0, 0.0, 0.0}}}}}};
  m["connections"] = {{{"from", "op.hand_wrench"}, {"to", "master.external_wrench"}},
                      {{"from", "anchor.measured_cp"}, {"to", "master.servo_cp"}},
                      {{"from", "master.measured_cp"}, {"to", "op.master_cp"}, {"delay", 1}},
                      {{"from", "master.measured_cv"}, {"to", "op.master_cv"}, {"delay", 1}},
                      {{"from", "master.measured_cf"}, {"to", "op.felt_cf"}, {"delay", 1}}};
  return m;
}

/// Rising edges of ContactEvent::in_contact: where each touch was felt.
std::vector<msg::ContactEvent> Touches(const std::vector<msg::ContactEvent>& events) {
  std::vector<msg::ContactEvent> out;
  for (std::size_t k = 1; k < events.size(); ++k) {
    if (events[k].in_contact && !events[k - 1].in_contact) out.push_back(events[k]);
  }
  return out;
}

class ScriptedTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR, RSOI_SCRIPT_PLUGIN_DIR},
                                testing::CurrentTestName()};
};

TEST_F(ScriptedTest, PalpatesDescendIndentHoldLift) {
  // The hand lifts the handle to z = 0.02 against the anchor's PD (which pulls it down toward
  // z = 0, its "surface"), then palpates.
  const json script = {{{"action", "palpate"},
                        {"at", {0.0, 0.0, 0.02}},
                        {"depth_m", 0.004},
                        {"indent_time_s", 1.0},
                        {"hold_s", 0.5},
                        {"lift_time_s", 0.5},
                        {"descend_speed_mps", 0.01}}};
  auto& d = h_.Create(SurfaceRig(5.0, script));
  auto& touch = h_.Tap(d, "op", "palpation");
  auto& desired = h_.Tap(d, "op", "desired_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto events = testing::Drain<msg::ContactEvent>(touch);
  const auto targets = testing::Drain<msg::Pose>(desired);
  const auto touches = Touches(events);
  ASSERT_EQ(touches.size(), 1u);
  // Above the surface the anchor pulls the handle down (felt force < 0); contact is felt a
  // fraction of a millimetre below z = 0, where the push-up exceeds 0.15 N.
  EXPECT_LT(touches[0].location.z(), 0.0);
  EXPECT_GT(touches[0].location.z(), -0.002);
  const auto contact_tick = static_cast<std::size_t>(
      std::find_if(events.begin(), events.end(), [](const auto& e) { return e.in_contact; }) - events.begin());
  const double anchor_z = targets[contact_tick].position.z();
  // Indent 4 mm over 1 s (linear), hold 0.5 s, then lift back to the start height.
  EXPECT_NEAR(targets[contact_tick + 500].position.z(), anchor_z - 0.002, 1e-4);
  EXPECT_NEAR(targets[contact_tick + 1000].position.z(), anchor_z - 0.004, 1e-4);
  EXPECT_NEAR(targets[contact_tick + 1400].position.z(), anchor_z - 0.004, 1e-4);
  EXPECT_TRUE(events[contact_tick + 1400].in_contact);
  EXPECT_GT(events[contact_tick + 1400].normal_force, 1.0)
      << "4 mm of hand travel into the hand (800 N/m) and the anchor (500 N/m) in series";
  EXPECT_FALSE(events[contact_tick + 1600].in_contact) << "lifting";
  EXPECT_NEAR(targets.back().position.z(), 0.02, 1e-9);
}

TEST_F(ScriptedTest, GivesUpAndLiftsWhenNothingIsFelt) {
  const json script = {{{"action", "palpate"}, {"at", {0.0, 0.0, 0.02}}, {"max_descent_m", 0.01}}};
  json m = SurfaceRig(3.0, script);
  m["connections"].erase(4);  // no felt force: the hand feels nothing
  auto& d = h_.Create(m);
  auto& touch = h_.Tap(d, "op", "palpation");
  auto& desired = h_.Tap(d, "op", "desired_cp");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto targets = testing::Drain<msg::Pose>(desired);
  EXPECT_TRUE(Touches(testing::Drain<msg::ContactEvent>(touch)).empty());
  double lowest = 1.0;
  bool above = false;  // the hand starts at the handle (z = 0) and first moves up to z = 0.02
  for (const auto& p : targets) {
    above = above || p.position.z() > 0.0199;
    if (above) lowest = std::min(lowest, p.position.z());
  }
  EXPECT_NEAR(lowest, 0.01, 2e-5) << "descended max_descent_m, no further";
  EXPECT_NEAR(targets.back().position.z(), 0.02, 1e-9);
}

TEST_F(ScriptedTest, RasterPalpatesAGridInSerpentineOrder) {
  const json script = {{{"action", "raster"},
                        {"corner", {-0.005, -0.005, 0.01}},
                        {"size_m", {0.01, 0.01}},
                        {"counts", {2, 2}},
                        {"depth_m", 0.002},
                        {"indent_time_s", 0.3},
                        {"hold_s", 0.1},
                        {"lift_time_s", 0.3}}};
  auto& d = h_.Create(SurfaceRig(8.0, script));
  auto& touch = h_.Tap(d, "op", "palpation");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto touches = Touches(testing::Drain<msg::ContactEvent>(touch));
  ASSERT_EQ(touches.size(), 4u);
  const std::vector<Eigen::Vector2d> expected = {{-0.005, -0.005}, {0.005, -0.005}, {0.005, 0.005}, {-0.005, 0.005}};
  // The anchor's PD also pulls sideways, so the handle sits at 800 / (800 + 500) of the hand's offset.
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_LT((touches[k].location.head<2>() - expected[k] * (800.0 / 1300.0)).norm(), 5e-4) << k;
  }
}

// A refine step, with a stiffness map of nine scripted palpations 10 mm apart, the centre one hard
// (as stiffness_map paints them; no camera needed for the texture): the hand palpates the lattice
// points (5 mm apart) of the region above the map's half maximum, widened by the margin — the
// 3 x 3 around the hard one — in serpentine rows.
TEST_F(ScriptedTest, RefinePalpatesTheLatticeAroundWhatTheMapShowsAsHard) {
  json palpations = json::array();
  int n = 0;
  for (int j = -1; j <= 1; ++j) {
    for (int i = -1; i <= 1; ++i) {
      palpations.push_back({{"at", {0.01 * i, 0.01 * j, 0.0}},
                            {"k", i == 0 && j == 0 ? 9500.0 : 5000.0},
                            {"from_s", 0.01 + 0.12 * n},
                            {"to_s", 0.12 + 0.12 * n}});
      ++n;
    }
  }
  const json script = {{{"action", "hold"}, {"duration_s", 1.5}},
                       {{"action", "refine"},
                        {"corner", {0.0, 0.0, 0.01}},
                        {"spacing_m", 0.005},
                        {"margin_m", 0.0025},
                        {"max_points", 16},
                        {"descend_speed_mps", 0.02},
                        {"depth_m", 0.002},
                        {"indent_time_s", 0.2},
                        {"hold_s", 0.05},
                        {"lift_time_s", 0.2}}};
  json m = SurfaceRig(20.0, script);
  m["instances"].push_back({{"id", "script"},
                            {"plugin", "test_palpation_script"},
                            {"config",
                             {{"palpations", palpations},
                              {"camera_translation", {0, 0, 0}},
                              {"camera_rotation_xyzw", {0, 0, 0, 1}},
                              {"local_translation", {-0.05, -0.05, 0.0}}}}});
  m["instances"].push_back({{"id", "map"}, {"plugin", "stiffness_map"}, {"trigger", {{"rate_hz", 30}}}});
  m["instances"].push_back({{"id", "camera"},
                            {"plugin", "stereo_camera_sim"},
                            {"trigger", {{"rate_hz", 10}}},
                            {"config", {{"width", 16}, {"height", 12}, {"supersample", 1}}}});
  for (const json& c :
       json::array({{{"from", "script.estimate"}, {"to", "map.estimate"}, {"policy", "queue"}, {"depth", 64}},
                    {{"from", "script.camera_to_robot"}, {"to", "map.camera_to_robot"}},
                    {{"from", "script.local_to_robot"}, {"to", "map.local_to_robot"}},
                    {{"from", "camera.stereo"}, {"to", "map.stereo"}},
                    {{"from", "camera.camera_info"}, {"to", "map.camera_info"}},
                    {{"from", "map.map_values"}, {"to", "op.map_values"}, {"delay", 1}},
                    {{"from", "script.local_to_robot"}, {"to", "op.local_to_robot"}}})) {
    m["connections"].push_back(c);
  }
  auto& d = h_.Create(m);
  auto& touch = h_.Tap(d, "op", "palpation");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto touches = Touches(testing::Drain<msg::ContactEvent>(touch));
  ASSERT_EQ(touches.size(), 9u);
  for (std::size_t k = 0; k < touches.size(); ++k) {
    const int row = static_cast<int>(k) / 3;
    const int j = row - 1;
    const int i = (row % 2 == 0 ? static_cast<int>(k) % 3 : 2 - static_cast<int>(k) % 3) - 1;  // serpentine
    const Eigen::Vector2d expected(0.005 * i, 0.005 * j);
    // The anchor's PD also pulls sideways, so the handle sits at 800 / (800 + 500) of the hand's offset.
    EXPECT_LT((touches[k].location.head<2>() - expected * (800.0 / 1300.0)).norm(), 5e-4) << k;
  }
}

TEST_F(ScriptedTest, ARefineStepWithoutTheMapIsRefusedAtConfigure) {
  auto& d = h_.Create(SurfaceRig(1.0, {{{"action", "refine"}, {"corner", {0.0, 0.0, 0.01}}}}));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  const std::string e = d.FindInstance("op")->stats().last_error;
  EXPECT_NE(e.find("/instances/0/config/script: a refine step palpates around what the stiffness map shows: connect "
                   "map_values (stiffness_map.map_values)"),
            std::string::npos)
      << e;
}

TEST_F(ScriptedTest, TracesAPathAtTheRequestedForce) {
  const json script = {
      {{"action", "trace"}, {"path", {{0.0, 0.0}, {0.01, 0.0}}}, {"z", 0.01}, {"force_n", 1.0}, {"speed_mps", 0.005}}};
  auto& d = h_.Create(SurfaceRig(5.0, script));
  auto& touch = h_.Tap(d, "op", "palpation");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto events = testing::Drain<msg::ContactEvent>(touch);
  ASSERT_EQ(Touches(events).size(), 1u);
  // Late in the trace the felt push-up has settled near the target (the anchor pulls x back too).
  double last_in_contact = 0.0;
  for (const auto& e : events) {
    if (e.in_contact) last_in_contact = e.normal_force;
  }
  EXPECT_NEAR(last_in_contact, 1.0, 0.2);
}

/// The hand on the testbed: master and slave coupled by position_position, the slave on the
/// prostate phantom (as manifests/palpation.json), one palpation of its lump hill's flat top.
json Testbed(const json& palpate, double coupling_n_per_m) {
  json m = testing::DeploymentHarness::Manifest(2.5);
  m["instances"] = {
      {{"id", "op"},
       {"plugin", "scripted"},
       {"config", {{"script", json::array({palpate})}, {"coupling_stiffness_n_per_m", coupling_n_per_m}}}},
      {{"id", "master"},
       {"plugin", "sim_arm"},
       {"config", {{"mass_kg", 0.075}, {"initial_position", {0.035, 0.0, -0.006}}, {"frame_id", "master"}}}},
      {{"id", "controller"},
       {"plugin", "position_position"},
       {"config",
        {{"slave_kp_n_per_m", 400}, {"slave_kd_ns_per_m", 6}, {"master_kp_n_per_m", 400}, {"master_kd_ns_per_m", 6}}}},
      {{"id", "slave"},
       {"plugin", "sim_arm"},
       {"config", {{"mass_kg", 0.136}, {"initial_position", {0.035, 0.0, -0.006}}, {"frame_id", "slave"}}}},
      {{"id", "phantom"},
       {"plugin", "tissue_phantom"},
       {"config", {{"phantom", RSOI_PHANTOM_DIR "/prostate.json"}, {"origin_m", {-0.07, -0.06, -0.04}}}}}};
  m["connections"] = {{{"from", "op.hand_wrench"}, {"to", "master.external_wrench"}},
                      {{"from", "master.measured_cp"}, {"to", "op.master_cp"}, {"delay", 1}},
                      {{"from", "master.measured_cv"}, {"to", "op.master_cv"}, {"delay", 1}},
                      {{"from", "master.measured_cf"}, {"to", "op.felt_cf"}, {"delay", 1}},
                      {{"from", "master.measured_cp"}, {"to", "controller.master_cp"}},
                      {{"from", "master.measured_cv"}, {"to", "controller.master_cv"}},
                      {{"from", "slave.measured_cp"}, {"to", "controller.slave_cp"}, {"delay", 1}},
                      {{"from", "slave.measured_cv"}, {"to", "controller.slave_cv"}, {"delay", 1}},
                      {{"from", "controller.slave_servo_cf"}, {"to", "slave.servo_cf"}},
                      {{"from", "controller.master_servo_cf"}, {"to", "master.servo_cf"}, {"delay", 1}},
                      {{"from", "slave.measured_cp"}, {"to", "phantom.tool_pose"}},
                      {{"from", "slave.measured_cv"}, {"to", "phantom.tool_twist"}},
                      {{"from", "phantom.wrench"}, {"to", "slave.external_wrench"}, {"delay", 1}}};
  return m;
}

json FastPalpation() {
  return {{"action", "palpate"}, {"at", {0.035, 0.0, -0.006}}, {"descend_speed_mps", 0.05},
          {"depth_m", 0.003},    {"indent_time_s", 0.2},       {"hold_s", 0.2},
          {"lift_time_s", 0.2},  {"move_speed_mps", 0.1}};
}

struct TestbedRun {
  std::vector<msg::ContactEvent> felt;    // the operator's palpation port
  std::vector<msg::ContactEvent> tissue;  // the phantom's ground-truth contact
  std::vector<msg::Pose> handle;
  std::vector<msg::Twist> handle_v;
  std::vector<msg::Pose> tool;
};

TEST_F(ScriptedTest, AtFiveCentimetresASecondTheHandFeelsTheTissueNotTheAirAndTheHandleReachesTheDepth) {
  auto run = [&](const json& palpate, double coupling) {
    auto& d = h_.Create(Testbed(palpate, coupling));
    auto& felt = h_.Tap(d, "op", "palpation");
    auto& tissue = h_.Tap(d, "phantom", "contact");
    auto& handle = h_.Tap(d, "master", "measured_cp");
    auto& handle_v = h_.Tap(d, "master", "measured_cv");
    auto& tool = h_.Tap(d, "slave", "measured_cp");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    return TestbedRun{testing::Drain<msg::ContactEvent>(felt), testing::Drain<msg::ContactEvent>(tissue),
                      testing::Drain<msg::Pose>(handle), testing::Drain<msg::Twist>(handle_v),
                      testing::Drain<msg::Pose>(tool)};
  };
  auto first = [](const std::vector<msg::ContactEvent>& e) {
    return static_cast<std::size_t>(std::find_if(e.begin(), e.end(), [](const auto& c) { return c.in_contact; }) -
                                    e.begin());
  };
  // As the script was: the speed steps to 0.05 m/s, the master jumps ahead of the slave and the
  // coupling's push-back is felt as contact in the air, before the tool touches anything.
  const TestbedRun abrupt = run(FastPalpation(), 0.0);
  ASSERT_LT(first(abrupt.felt), abrupt.felt.size());
  EXPECT_LT(first(abrupt.felt), first(abrupt.tissue)) << "felt before the tool touched the tissue";

  json smooth = FastPalpation();
  smooth["descend_ramp_s"] = 0.08;
  smooth["indent_closed_loop"] = true;
  const TestbedRun r = run(smooth, 400.0);  // position_position's master_kp
  const std::size_t touched = first(r.tissue);
  const std::size_t felt = first(r.felt);
  ASSERT_LT(touched, r.tissue.size());
  ASSERT_LT(felt, r.felt.size());
  EXPECT_GE(felt, touched) << "contact felt only once the tool touches the tissue";
  EXPECT_EQ(Touches(r.tissue).size() + (r.tissue[0].in_contact ? 1u : 0u), 1u) << "one touch, no bounce";
  // The descent speed where the tissue was touched, and the depth at the end of the hold.
  const double speed = -r.handle_v[touched].linear.z();
  const std::size_t end_of_hold = felt + 390;  // indent 0.2 s + hold 0.2 s, 10 ms before the lift
  const double handle_depth = r.felt[felt].location.z() - r.handle[end_of_hold].position.z();
  const double tool_depth = r.tool[touched].position.z() - r.tool[end_of_hold].position.z();
  std::printf(
      "descent at %.4f m/s when the tool touched; handle %.3f mm below where contact was felt, tool %.3f mm "
      "below where it touched the tissue (commanded 3 mm)\n",
      speed, handle_depth * 1e3, tool_depth * 1e3);
  EXPECT_NEAR(speed, 0.05, 0.005);
  EXPECT_NEAR(tool_depth, 0.003, 0.0003);
  EXPECT_GT(handle_depth, tool_depth) << "the handle goes deeper: the tissue holds the tool back";
  EXPECT_TRUE(r.felt[end_of_hold].in_contact);
}

TEST_F(ScriptedTest, FreeMovementIsSeededAndDeterministic) {
  const json script = {{{"action", "free"}, {"duration_s", 1.0}, {"amplitude_m", {0.01, 0.01, 0.005}}}};
  auto run = [&](int seed) {
    auto& d = h_.Create(SurfaceRig(1.2, script, {{"seed", seed}}));
    auto& desired = h_.Tap(d, "op", "desired_cp");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : testing::Drain<msg::Pose>(desired)) out.push_back(p.position);
    return out;
  };
  const auto a = run(1);
  const auto b = run(1);
  const auto c = run(2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_LT(a.back().norm(), 1e-9) << "a free movement ends where it began (the handle's start)";
}

}  // namespace
}  // namespace rsoi
