// Whole deployments of test plugins in sim time: ordering, delays, fault containment, critical
// stops, stale inputs, modes and determinism.
#include "exec/deployment.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <type_traits>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi::framework {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class DeploymentTest : public ::testing::Test {
 protected:
  Deployment& Create(const json& manifest) { return h_.Create(manifest); }
  IntraChannel& Tap(Deployment& d, const std::string& instance, const std::string& port) {
    return h_.Tap(d, instance, port);
  }
  static std::vector<msg::Vector3> Drain(IntraChannel& tap) { return testing::Drain<msg::Vector3>(tap); }
  static json Base(double duration = 0.1) { return testing::DeploymentHarness::Manifest(duration); }
  const std::string& OutDir() const { return h_.output_dir(); }

 private:
  testing::DeploymentHarness h_{{RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

// plugin_of points into the registry: a copy would dangle, a move must not.
static_assert(!std::is_copy_constructible_v<ValidatedDeployment> && !std::is_copy_assignable_v<ValidatedDeployment>);
static_assert(std::is_nothrow_move_constructible_v<ValidatedDeployment>);

TEST(ValidatedDeployment, StaysValidWhenMovedAndItsSourceIsGone) {
  testing::DeploymentHarness h{{RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
  json m = testing::DeploymentHarness::Manifest(0.1);
  m["instances"] = {{{"id", "a"}, {"plugin", "test_relay"}}};
  std::optional<ValidatedDeployment> source(h.Validate(m));
  ValidatedDeployment moved = std::move(*source);
  source.reset();
  ASSERT_EQ(moved.plugin_of.size(), 1u);
  EXPECT_EQ(moved.plugin_of[0]->name, "test_relay");
  EXPECT_EQ(moved.plugin_of[0], &moved.registry.plugins().at("test_relay"));
}

TEST_F(DeploymentTest, RunsEveryPeriodicInstanceAtItsRateInSimTime) {
  json m = Base(0.5);
  m["instances"] = {{{"id", "fast"}, {"plugin", "test_relay"}},
                    {{"id", "slow"}, {"plugin", "test_relay"}, {"trigger", {{"rate_hz", 30}}}}};
  auto& d = Create(m);
  EXPECT_EQ(d.Run(), ExitCode::kOk);
  EXPECT_EQ(d.FindInstance("fast")->stats().steps, 500u);
  EXPECT_EQ(d.FindInstance("slow")->stats().steps, 15u);  // t = 0, 1/30, ..., 14/30 < 0.5
  const json s = d.Summary();
  EXPECT_EQ(s["instances"][0]["rate_hz"], 1000.0);
  EXPECT_EQ(s["instances"][0]["state"], "finalized");
  EXPECT_TRUE(fs::exists(OutDir() + "/summary.json"));
}

TEST_F(DeploymentTest, ChainRunsInTopologicalOrderWithinOneTick) {
  json m = Base(0.01);
  // Declared reader-first: the scheduler must still run c -> b -> a within each tick.
  m["instances"] = {{{"id", "a"}, {"plugin", "test_relay"}},
                    {{"id", "b"}, {"plugin", "test_relay"}},
                    {{"id", "c"}, {"plugin", "test_relay"}}};
  m["connections"] = {{{"from", "c.out"}, {"to", "b.in"}}, {{"from", "b.out"}, {"to", "a.in"}}};
  auto& d = Create(m);
  IntraChannel& tap = Tap(d, "a", "out");
  ASSERT_EQ(d.Run(), ExitCode::kOk);
  const auto samples = Drain(tap);
  ASSERT_EQ(samples.size(), 10u);
  // c writes seq + 1; b and a add 1 each; z is a's read status: 2 = new in the same tick.
  EXPECT_EQ(samples[0].value.x(), 4.0);
  EXPECT_EQ(samples[0].value.z(), static_cast<double>(ReadStatus::kNew));
  EXPECT_EQ(samples[9].value.x(), 13.0);
}

TEST_F(DeploymentTest, UnitDelayBreaksACycleAndDelaysByOneTick) {
  json m = Base(0.005);
  m["instances"] = {{{"id", "a"}, {"plugin", "test_relay"}}, {{"id", "b"}, {"plugin", "test_relay"}}};
  m["connections"] = {{{"from", "a.out"}, {"to", "b.in"}}, {{"from", "b.out"}, {"to", "a.in"}, {"delay", 1}}};
  auto& d = Create(m);
  IntraChannel& tap = Tap(d, "a", "out");
  ASSERT_EQ(d.Run(), ExitCode::kOk);
  const auto samples = Drain(tap);
  ASSERT_EQ(samples.size(), 5u);
  EXPECT_EQ(samples[0].value.z(), static_cast<double>(ReadStatus::kNoData)) << "nothing is visible in the first tick";
  EXPECT_EQ(samples[1].value.z(), static_cast<double>(ReadStatus::kNew));
  // a(t) = b(t-1) + 1 and b(t) = a(t) + 1, so a grows by 2 per tick from a(0) = 0 + 1.
  EXPECT_EQ(samples[1].value.x(), samples[0].value.x() + 2.0);
}

TEST_F(DeploymentTest, AThrowingPluginGoesToErrorAndTheRestKeepsRunning) {
  json m = Base(0.1);
  m["instances"] = {{{"id", "bad"}, {"plugin", "test_thrower"}, {"config", {{"after", 5}}}},
                    {{"id", "good"}, {"plugin", "test_relay"}}};
  auto& d = Create(m);
  IntraChannel& tap = Tap(d, "bad", "count");
  EXPECT_EQ(d.Run(), ExitCode::kOk) << "a non-critical fault does not stop the deployment";
  const Instance& bad = *d.FindInstance("bad");
  EXPECT_EQ(bad.state(), LifecycleState::kError);
  EXPECT_EQ(bad.stats().steps, 5u);
  EXPECT_EQ(bad.stats().errors, 1u);
  EXPECT_EQ(bad.stats().last_error, "OnStep: injected fault after 5 steps");
  EXPECT_EQ(d.FindInstance("good")->stats().steps, 100u);
  const auto samples = Drain(tap);
  ASSERT_FALSE(samples.empty());
  EXPECT_EQ(samples.back().value.y(), 1.0) << "the safe-state hook ran";
  EXPECT_EQ(d.Summary()["instances"][0]["state"], "error");
}

TEST_F(DeploymentTest, ErrorReturnsAndNonStandardExceptionsAreContainedToo) {
  json m = Base(0.02);
  m["instances"] = {{{"id", "e1"}, {"plugin", "test_thrower"}, {"config", {{"after", 2}, {"where", "step_error"}}}},
                    {{"id", "e2"}, {"plugin", "test_thrower"}, {"config", {{"after", 3}, {"where", "non_standard"}}}},
                    {{"id", "e3"}, {"plugin", "test_thrower"}, {"config", {{"after", 1}, {"where", "safe_state"}}}}};
  auto& d = Create(m);
  EXPECT_EQ(d.Run(), ExitCode::kOk);
  EXPECT_EQ(d.FindInstance("e1")->stats().last_error, "OnStep: returned kError");
  EXPECT_EQ(d.FindInstance("e2")->stats().last_error, "OnStep: a non-standard exception");
  EXPECT_EQ(d.FindInstance("e3")->state(), LifecycleState::kError) << "a throwing safe-state hook is contained";
}

TEST_F(DeploymentTest, ACriticalFaultStopsEverythingWithANonZeroExit) {
  json m = Base(1.0);
  m["instances"] = {{{"id", "bad"}, {"plugin", "test_thrower"}, {"critical", true}, {"config", {{"after", 50}}}},
                    {{"id", "good"}, {"plugin", "test_relay"}}};
  auto& d = Create(m);
  EXPECT_EQ(d.Run(), ExitCode::kCriticalFault);
  EXPECT_EQ(d.FindInstance("good")->stats().steps, 51u) << "the tick in which it failed completes, then all stop";
  EXPECT_EQ(d.FindInstance("good")->state(), LifecycleState::kFinalized);
  EXPECT_EQ(d.Summary()["stop_reason"], "critical instance 'bad' failed: OnStep: injected fault after 50 steps");
}

TEST_F(DeploymentTest, AConfigureFailureStopsBeforeAnythingRuns) {
  json m = Base(0.1);
  m["instances"] = {{{"id", "bad"}, {"plugin", "test_thrower"}, {"config", {{"where", "configure"}}}},
                    {{"id", "good"}, {"plugin", "test_relay"}}};
  auto& d = Create(m);
  EXPECT_EQ(d.Run(), ExitCode::kSetup);
  EXPECT_EQ(d.FindInstance("good")->stats().steps, 0u);
  EXPECT_EQ(d.FindInstance("bad")->stats().last_error, "OnConfigure: injected fault in OnConfigure");
  EXPECT_EQ(d.Summary()["stop_reason"], "configuration failed");
}

TEST_F(DeploymentTest, AStaleInputMakesTheRobotHoldAndIsCounted) {
  json m = Base(0.1);
  m["instances"] = {{{"id", "cmd"}, {"plugin", "test_relay"}}, {{"id", "robot"}, {"plugin", "test_follower"}}};
  m["connections"] = {{{"from", "cmd.out"}, {"to", "robot.target"}, {"max_age", 0.005}}};
  m["modes"] = {{"initial", "on"},
                {"sets", {{"on", {"cmd"}}, {"off", json::array()}}},
                {"schedule", {{{"at", 0.05}, {"mode", "off"}}}}};
  auto& d = Create(m);
  IntraChannel& status = Tap(d, "robot", "status");
  IntraChannel& position = Tap(d, "robot", "position");
  ASSERT_EQ(d.Run(), ExitCode::kOk);
  const auto st = Drain(status);
  const auto pos = Drain(position);
  ASSERT_EQ(st.size(), 100u);
  EXPECT_EQ(st[49].value.x(), static_cast<double>(ReadStatus::kNew));
  EXPECT_EQ(st[50].value.x(), static_cast<double>(ReadStatus::kOld)) << "the source stopped at 50 ms";
  EXPECT_EQ(st[54].value.x(), static_cast<double>(ReadStatus::kOld)) << "5 ms old is not yet stale";
  EXPECT_EQ(st[55].value.x(), static_cast<double>(ReadStatus::kStale));
  EXPECT_EQ(st[55].value.z(), 1.0) << "holding";
  EXPECT_EQ(pos[99].value, pos[49].value) << "a robot whose input went stale holds still";
  EXPECT_EQ(d.Summary()["connections"][0]["stale_events"], 1);
  // Stale inputs are the component's to handle (Read() says kStale; component.hpp, DESIGN §3):
  // the runtime counts them and does not call OnSafeState for them.
  EXPECT_EQ(d.Summary()["instances"][1]["safe_states"], 0);
}

TEST_F(DeploymentTest, AModeCommandSwitchesInstancesAndIsAcknowledged) {
  json m = Base(0.5);
  m["instances"] = {{{"id", "console"}, {"plugin", "test_mode_commander"}, {"config", {{"at_s", 0.2}, {"mode", "b"}}}},
                    {{"id", "in_a"}, {"plugin", "test_relay"}},
                    {{"id", "in_b"}, {"plugin", "test_relay"}},
                    {{"id", "shared"}, {"plugin", "test_relay"}}};
  m["connections"] = {{{"from", "console.command"}, {"to", "runtime.mode_command"}},
                      {{"from", "runtime.mode_ack"}, {"to", "console.ack"}}};
  m["modes"] = {{"initial", "a"}, {"sets", {{"a", {"in_a", "shared"}}, {"b", {"in_b", "shared"}}}}};
  auto& d = Create(m);
  IntraChannel& acked = Tap(d, "console", "acked");
  ASSERT_EQ(d.Run(), ExitCode::kOk);
  const auto acks = Drain(acked);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].value, Eigen::Vector3d(7, 1, 1)) << "request 7 acknowledged, success, one instance entered";
  // The command is sent in the 100 Hz console tick at 0.2 s and applied before the next tick.
  const auto a_steps = d.FindInstance("in_a")->stats().steps;
  const auto b_steps = d.FindInstance("in_b")->stats().steps;
  EXPECT_EQ(a_steps + b_steps, 500u);
  EXPECT_NEAR(static_cast<double>(a_steps), 200.0, 2.0);
  EXPECT_EQ(d.FindInstance("shared")->stats().steps, 500u) << "shared instances run on untouched";
  const json s = d.Summary();
  EXPECT_EQ(s["mode"], "b");
  ASSERT_EQ(s["mode_changes"].size(), 1u);
  EXPECT_EQ(s["mode_changes"][0]["activated"], json::array({"in_b"}));
  EXPECT_EQ(s["mode_changes"][0]["deactivated"], json::array({"in_a"}));
}

TEST_F(DeploymentTest, OnInputInstancesRunWhenTheirInputHasNewData) {
  json m = Base(0.1);
  m["instances"] = {{{"id", "src"}, {"plugin", "test_relay"}, {"trigger", {{"rate_hz", 200}}}},
                    {{"id", "sink"}, {"plugin", "test_any_sink"}}};
  m["connections"] = {{{"from", "src.wrench"}, {"to", "sink.in"}, {"policy", "queue"}, {"depth", 4}}};
  auto& d = Create(m);
  ASSERT_EQ(d.Run(), ExitCode::kOk);
  EXPECT_EQ(d.FindInstance("sink")->stats().steps, 20u);
  EXPECT_EQ(d.Summary()["connections"][0]["read"], 20);
}

TEST_F(DeploymentTest, SimRunsAreBitForBitRepeatable) {
  json m = Base(0.2);
  m["instances"] = {{{"id", "a"}, {"plugin", "test_relay"}},
                    {{"id", "b"}, {"plugin", "test_relay"}, {"trigger", {{"rate_hz", 333}}}}};
  m["connections"] = {{{"from", "a.out"}, {"to", "b.in"}}};
  std::vector<msg::Vector3> first;
  for (int run = 0; run < 2; ++run) {
    auto& d = Create(m);
    IntraChannel& tap = Tap(d, "b", "out");
    ASSERT_EQ(d.Run(), ExitCode::kOk);
    auto samples = Drain(tap);
    if (run == 0) {
      first = samples;
    } else {
      ASSERT_EQ(samples.size(), first.size());
      for (std::size_t i = 0; i < samples.size(); ++i) {
        EXPECT_EQ(samples[i].value, first[i].value);
        EXPECT_EQ(samples[i].header.stamp_ns, first[i].header.stamp_ns);
      }
    }
  }
}

TEST_F(DeploymentTest, APluginBuiltForAnotherAbiIsRefusedAtLoad) {
  json m = Base(0.1);
  m["instances"] = {{{"id", "x"}, {"plugin", "test_bad_abi"}}};
  try {
    (void)Create(m);
    FAIL() << "expected SetupError";
  } catch (const SetupError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].pointer, "/instances/0/plugin");
    EXPECT_NE(e.diagnostics()[0].message.find("was built for plugin ABI version 99 but this runtime has ABI version 2"),
              std::string::npos);
  }
}

TEST_F(DeploymentTest, RealClockRunsAndReportsItsScheduling) {
  json m = Base(0.05);
  m["clock"] = "real";
  m["instances"] = {{{"id", "a"}, {"plugin", "test_relay"}}};
  auto& d = Create(m);
  ASSERT_EQ(d.Run(), ExitCode::kOk);
  const json s = d.Summary();
  EXPECT_GT(s["instances"][0]["steps"].get<int>(), 0);
  EXPECT_TRUE(s.contains("realtime_scheduling"));
  EXPECT_TRUE(s["rate_groups"][0].contains("wake_latency_ns"));
}

TEST_F(DeploymentTest, RealClockRunsEachRateGroupOnItsOwnThreadAndChangesModes) {
  json m = Base(0.2);
  m["clock"] = "real";
  m["instances"] = {{{"id", "fast"}, {"plugin", "test_relay"}},
                    {{"id", "slow"}, {"plugin", "test_relay"}, {"trigger", {{"rate_hz", 50}}}},
                    {{"id", "robot"}, {"plugin", "test_follower"}}};
  m["connections"] = {{{"from", "slow.out"}, {"to", "robot.target"}, {"max_age", 0.1}}};
  m["modes"] = {{"initial", "a"},
                {"sets", {{"a", {"slow"}}, {"b", json::array()}}},
                {"schedule", {{{"at", 0.1}, {"mode", "b"}}}}};
  auto& d = Create(m);
  ASSERT_EQ(d.Run(), ExitCode::kOk);
  const json s = d.Summary();
  EXPECT_EQ(s["rate_groups"].size(), 2u);
  EXPECT_GT(s["instances"][0]["steps"].get<int>(), 0);
  EXPECT_GT(s["instances"][1]["steps"].get<int>(), 0);
  EXPECT_EQ(s["mode"], "b");
  EXPECT_EQ(s["instances"][1]["state"], "finalized");
}

TEST(DeriveSeed, DependsOnManifestSeedAndInstanceId) {
  EXPECT_EQ(DeriveSeed(1, "a"), DeriveSeed(1, "a"));
  EXPECT_NE(DeriveSeed(1, "a"), DeriveSeed(2, "a"));
  EXPECT_NE(DeriveSeed(1, "a"), DeriveSeed(1, "b"));
}

}  // namespace
}  // namespace rsoi::framework
