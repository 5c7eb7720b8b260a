#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

json Constant(const char* id, std::vector<double> force) {
  return {{"id", id},
          {"plugin", "signal_source"},
          {"config", {{"shape", "constant"}, {"amplitude", force}, {"frame_id", "master"}}}};
}

class WrenchSumTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(WrenchSumTest, AddsTheFreshOptionalInputsToThePrimary) {
  json m = testing::DeploymentHarness::Manifest(0.02);
  m["instances"] = {Constant("a", {1.0, 0.0, 0.0}),
                    Constant("b", {0.0, 2.0, 0.0}),
                    Constant("c", {0.0, 0.0, 3.0}),
                    {{"id", "sum"}, {"plugin", "wrench_sum"}}};
  m["connections"] = {{{"from", "a.wrench"}, {"to", "sum.primary"}},
                      {{"from", "b.wrench"}, {"to", "sum.add0"}},
                      {{"from", "c.wrench"}, {"to", "sum.add2"}}};
  auto& d = h_.Create(m);
  auto& out = h_.Tap(d, "sum", "sum");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto w = testing::Drain<msg::Wrench>(out);
  ASSERT_EQ(w.size(), 20u);
  for (const auto& x : w) EXPECT_EQ(x.force, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(w.back().header.frame_id, "master");
}

TEST_F(WrenchSumTest, AStaleOptionalInputAddsZeroAndAStalePrimaryStopsTheOutput) {
  json m = testing::DeploymentHarness::Manifest(0.3);
  m["instances"] = {
      Constant("a", {1.0, 0.0, 0.0}), Constant("b", {0.0, 2.0, 0.0}), {{"id", "sum"}, {"plugin", "wrench_sum"}}};
  m["connections"] = {{{"from", "a.wrench"}, {"to", "sum.primary"}, {"max_age", 0.005}},
                      {{"from", "b.wrench"}, {"to", "sum.add1"}, {"max_age", 0.005}}};
  // b stops at 0.1 s, a at 0.2 s.
  m["modes"] = {{"initial", "both"},
                {"sets", {{"both", {"a", "b"}}, {"primary_only", {"a"}}, {"none", json::array()}}},
                {"schedule", {{{"at", 0.1}, {"mode", "primary_only"}}, {{"at", 0.2}, {"mode", "none"}}}}};
  auto& d = h_.Create(m);
  auto& out = h_.Tap(d, "sum", "sum");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const auto w = testing::Drain<msg::Wrench>(out);
  ASSERT_GT(w.size(), 150u);
  ASSERT_LT(w.size(), 220u) << "nothing is written once the primary is stale";
  EXPECT_EQ(w[50].force, Eigen::Vector3d(1.0, 2.0, 0.0));
  EXPECT_EQ(w[150].force, Eigen::Vector3d(1.0, 0.0, 0.0));
  for (const auto& x : w) EXPECT_TRUE(x.force.allFinite());
}

}  // namespace
}  // namespace rsoi
