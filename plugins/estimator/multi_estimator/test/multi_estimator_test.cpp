#include "estimator_plugin_tests.hpp"

namespace rsoi::estimation::testing {
namespace {

class MultiEstimatorTest : public EstimatorPluginTest {
 protected:
  MultiEstimatorTest() : EstimatorPluginTest("multi_estimator") {}
};

RSOI_ESTIMATOR_PLUGIN_TESTS(MultiEstimatorTest)

TEST_F(MultiEstimatorTest, NamesItsModelAndParameters) {
  const auto e = Run(nlohmann::json::object(), nlohmann::json::object(), 0.01);
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e[0].model, "kelvin_voigt");
  EXPECT_EQ(e[0].parameter_names[0], "b");
  EXPECT_EQ(e[0].parameter_names[1], "k");
}

TEST_F(MultiEstimatorTest, AnInvertedGridIsRefusedAtConfigure) {
  const std::string e = ConfigureError({{"stiffness_grid", {{"min", 100.0}, {"max", 10.0}}}});
  EXPECT_NE(e.find("/instances/1/config/stiffness_grid: expected max >= min, got [100.000000, 10.000000]"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace rsoi::estimation::testing
