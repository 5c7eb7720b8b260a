#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

class WrenchSelectTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

// Two mock robots stand in for two controllers: each one's measured_cf is its servo_cf input
// (a constant wrench from a parked mock), written every tick while it is active.
json Sources() {
  json m = testing::DeploymentHarness::Manifest(0.1);
  m["instances"] = {{{"id", "a"}, {"plugin", "mock_robot"}, {"config", json::object()}},
                    {{"id", "b"}, {"plugin", "mock_robot"}, {"config", json::object()}},
                    {{"id", "sel"}, {"plugin", "wrench_select"}, {"config", json::object()}}};
  m["connections"] = {{{"from", "a.measured_cf"}, {"to", "sel.in0"}}, {{"from", "b.measured_cf"}, {"to", "sel.in2"}}};
  return m;
}

TEST_F(WrenchSelectTest, ForwardsTheOnlyNewCommandAndNothingWhenTwoAreNew) {
  json m = Sources();
  m["modes"] = {{"initial", "a"},
                {"sets", {{"a", {"a"}}, {"b", {"b"}}, {"both", {"a", "b"}}}},
                {"schedule", {{{"at", 0.03}, {"mode", "b"}}, {{"at", 0.06}, {"mode", "both"}}}}};
  auto& d = h_.Create(m);
  auto& out = h_.Tap(d, "sel", "out");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto w = testing::Drain<msg::Wrench>(out);
  // 30 ticks from a, 30 from b, then nothing while both write.
  EXPECT_GE(w.size(), 56u);
  EXPECT_LE(w.size(), 62u);
  for (std::size_t k = 1; k < w.size(); ++k) EXPECT_EQ(w[k].header.seq, w[k - 1].header.seq + 1);
}

TEST_F(WrenchSelectTest, WritesNothingWithoutInputs) {
  json m = Sources();
  m["modes"] = {{"initial", "none"}, {"sets", {{"none", json::array()}, {"a", {"a"}}, {"b", {"b"}}}}};
  auto& d = h_.Create(m);
  auto& out = h_.Tap(d, "sel", "out");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_TRUE(testing::Drain<msg::Wrench>(out).empty());
}

}  // namespace
}  // namespace rsoi
