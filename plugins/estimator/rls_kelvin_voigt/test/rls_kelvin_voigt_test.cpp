#include "estimator_plugin_tests.hpp"

namespace rsoi::estimation::testing {
namespace {

class RlsKelvinVoigtTest : public EstimatorPluginTest {
 protected:
  RlsKelvinVoigtTest() : EstimatorPluginTest("rls_kelvin_voigt") {}
};

RSOI_ESTIMATOR_PLUGIN_TESTS(RlsKelvinVoigtTest)

TEST_F(RlsKelvinVoigtTest, NamesItsModelAndParameters) {
  const auto e = Run(nlohmann::json::object(), nlohmann::json::object(), 0.01);
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e[0].model, "kelvin_voigt");
  EXPECT_EQ(e[0].parameter_names[0], "b");
  EXPECT_EQ(e[0].parameter_names[1], "k");
}

}  // namespace
}  // namespace rsoi::estimation::testing
