// Every in-tree plugin passes the conformance suite; each deliberately broken test plugin fails
// the one check it breaks, with a message that says exactly what is wrong.
#include <filesystem>

#include <gtest/gtest.h>

#include "rsoi/testing/conformance_gtest.hpp"

namespace rsoi::testing {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> InTreePlugins() {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(RSOI_PLUGIN_DIR)) {
    if (e.path().filename() == "plugin.json") found.push_back(e.path().string());
  }
  std::sort(found.begin(), found.end());
  return found;
}

class InTreePlugin : public ::testing::TestWithParam<std::string> {};

TEST_P(InTreePlugin, Conforms) { EXPECT_TRUE(PluginConforms(GetParam())); }

INSTANTIATE_TEST_SUITE_P(All, InTreePlugin, ::testing::ValuesIn(InTreePlugins()), [](const auto& param_info) {
  return fs::path(param_info.param).parent_path().filename().string();
});

ConformanceOptions TestPlugins() {
  ConformanceOptions o;
  o.plugin_path = {RSOI_TEST_PLUGIN_DIR};
  o.search_default_paths = false;
  return o;
}

std::string Message(const ConformanceReport& r, std::string_view check) {
  const ConformanceCheck* c = r.Find(check);
  return c == nullptr ? "<no such check>" : c->message;
}

TEST(Conformance, WellBehavedTestPluginsConform) {
  for (const char* name : {"test_relay", "test_follower", "test_any_sink", "test_mode_commander"}) {
    EXPECT_TRUE(PluginConforms(name, TestPlugins())) << name;
  }
}

TEST(Conformance, AWrongAbiVersionFailsToLoadAndTheRestIsSkipped) {
  const auto r = RunConformance("test_bad_abi", TestPlugins());
  EXPECT_FALSE(r.passed());
  EXPECT_EQ(Message(r, kCheckLoads), r.library +
                                         " was built for plugin ABI version 99 but this runtime has ABI "
                                         "version 2; rebuild the plugin against this SDK");
  EXPECT_EQ(r.Find(kCheckLifecycle)->outcome, ConformanceCheck::Outcome::kSkip);
}

TEST(Conformance, PortsThatDisagreeWithPluginJsonFail) {
  const auto r = RunConformance("test_port_mismatch", TestPlugins());
  EXPECT_FALSE(PassesCheck(r, kCheckPluginJson));
  EXPECT_EQ(Message(r, kCheckPluginJson),
            "compiled-in ports differ from plugin.json: port \"in\" has type rsoi.msg.Vector3/1 in the library but "
            "rsoi.msg.Wrench/1 in plugin.json");
}

TEST(Conformance, AThrowingStepFailsTheLifecycleWalk) {
  const auto r = RunConformance("test_thrower", TestPlugins());
  EXPECT_EQ(Message(r, kCheckLifecycle),
            "stepping 200 times after activation failed (state error): OnStep: injected fault after 5 steps");
  EXPECT_EQ(Message(r, kCheckNoEscape),
            "after 5 step(s): OnStep: injected fault after 5 steps (the runtime contained it)");
  EXPECT_TRUE(PassesCheck(r, kCheckLoads));
}

TEST(Conformance, AnAllocatingRealtimeStepFails) {
  const auto r = RunConformance("test_allocating", TestPlugins());
  if (r.Find(kCheckNoAllocation)->outcome == ConformanceCheck::Outcome::kSkip) {
    GTEST_SKIP() << Message(r, kCheckNoAllocation);  // e.g. under AddressSanitizer
  }
  EXPECT_EQ(
      Message(r, kCheckNoAllocation),
      "OnStep allocated 400 time(s) in 200 steps after 3 warm-up steps, but plugin.json declares \"realtime\": true");
  EXPECT_TRUE(PassesCheck(r, kCheckLifecycle)) << "it is otherwise well behaved";
}

TEST(Conformance, StateSharedBetweenInstancesFails) {
  const auto r = RunConformance("test_global_state", TestPlugins());
  const std::string m = Message(r, kCheckInstances);
  EXPECT_TRUE(
      m.starts_with("instance dut0 wrote other values when a second instance ran beside it (port \"out\", "
                    "sample 1: "))
      << m;
  EXPECT_TRUE(m.ends_with("the instances share state (a static or global variable?)")) << m;
}

TEST(Conformance, ANanOutputOnAStaleInputFails) {
  const auto r = RunConformance("test_nan_on_stale", TestPlugins());
  EXPECT_EQ(Message(r, kCheckStaleInputs),
            "a NaN or infinite value on port \"out\" sample 26: Vector3.value.x is NaN (fed 20 samples, then none)");
}

// NaN inside a vector, a cloud's shared points and a joint array: found field by field, and named.
TEST(Conformance, ANanInsideAVectorACloudOrAJointArrayFailsWithTheFieldNamed) {
  const struct {
    const char* plugin;
    const char* port;
    const char* field;
  } cases[] = {{"test_nan_parameter", "estimate", "TissueEstimate.parameters[2]"},
               {"test_nan_point", "cloud", "PointCloud.data.xyz[42].z"},
               {"test_nan_effort", "measured_js", "JointState.effort[1]"}};
  for (const auto& c : cases) {
    const auto r = RunConformance(c.plugin, TestPlugins());
    EXPECT_EQ(Message(r, kCheckStaleInputs), std::string("a NaN or infinite value on port \"") + c.port +
                                                 "\" sample 26: " + c.field + " is NaN (fed 20 samples, then none)");
  }
}

TEST(Conformance, ARobotThatMovesOnAStaleCommandFails) {
  const auto r = RunConformance("test_drifting_robot", TestPlugins());
  const std::string m = Message(r, kCheckStaleInputs);
  EXPECT_TRUE(m.starts_with("robot output \"measured_cp\" moved by ")) << m;
  EXPECT_TRUE(m.ends_with(" m while its inputs were stale")) << m;
}

TEST(Conformance, AnUnknownPluginNameSaysWhereItLooked) {
  const auto r = RunConformance("test_rellay", TestPlugins());
  EXPECT_EQ(
      Message(r, kCheckLoads),
      std::string("no plugin named \"test_rellay\" (did you mean \"test_relay\"?) under ") + RSOI_TEST_PLUGIN_DIR);
}

TEST(Conformance, ReportsAsJson) {
  const auto r = RunConformance("test_relay", TestPlugins());
  const std::string j = r.ToJson();
  EXPECT_NE(j.find("\"passed\": true"), std::string::npos);
  EXPECT_NE(j.find("\"name\": \"independent_instances\""), std::string::npos);
}

}  // namespace
}  // namespace rsoi::testing
