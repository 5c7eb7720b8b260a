#include "estimator_plugin_tests.hpp"

namespace rsoi::estimation::testing {
namespace {

class AdaptiveIdentificationTest : public EstimatorPluginTest {
 protected:
  AdaptiveIdentificationTest() : EstimatorPluginTest("adaptive_identification") {}
};

RSOI_ESTIMATOR_PLUGIN_TESTS(AdaptiveIdentificationTest)

TEST_F(AdaptiveIdentificationTest, NamesItsModelAndParameters) {
  const auto e = Run(nlohmann::json::object(), nlohmann::json::object(), 0.01);
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e[0].model, "kelvin_voigt");
  EXPECT_EQ(e[0].parameter_names[0], "b");
  EXPECT_EQ(e[0].parameter_names[1], "k");
}

TEST_F(AdaptiveIdentificationTest, AGainThatIsNotPositiveDefiniteIsRefusedAtConfigure) {
  const std::string e = ConfigureError({{"gain_matrix", {1.0, 2.0, 2.0, 1.0}}});
  EXPECT_NE(e.find("/instances/1/config/gain_matrix: gain_matrix: expected a positive definite matrix"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace rsoi::estimation::testing
