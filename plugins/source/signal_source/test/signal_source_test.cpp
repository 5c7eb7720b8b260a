#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "rsoi/msg/all.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

class SignalSourceTest : public ::testing::Test {
 protected:
  std::vector<msg::Vector3> Run(const json& config, double duration = 0.01, const std::string& port = "vector3") {
    json m = testing::DeploymentHarness::Manifest(duration);
    m["instances"] = {{{"id", "s"}, {"plugin", "signal_source"}, {"config", config}}};
    auto& d = h_.Create(m);
    auto& tap = h_.Tap(d, "s", "vector3");
    auto& wrench = h_.Tap(d, "s", "wrench");
    EXPECT_EQ(d.Run(), framework::ExitCode::kOk);
    wrenches_ = testing::Drain<msg::Wrench>(wrench);
    (void)port;
    return testing::Drain<msg::Vector3>(tap);
  }
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
  std::vector<msg::Wrench> wrenches_;
};

TEST_F(SignalSourceTest, SineFollowsOffsetPlusAmplitudeTimesSine) {
  const auto s =
      Run({{"shape", "sine"}, {"amplitude", {2.0, 0.0, -1.0}}, {"offset", {0.0, 5.0, 0.0}}, {"frequency_hz", 10.0}});
  ASSERT_EQ(s.size(), 10u);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double t = 0.001 * static_cast<double>(k);
    const double sn = std::sin(2.0 * std::numbers::pi * 10.0 * t);
    EXPECT_DOUBLE_EQ(s[k].value.x(), 2.0 * sn);
    EXPECT_DOUBLE_EQ(s[k].value.y(), 5.0);
    EXPECT_DOUBLE_EQ(s[k].value.z(), -sn);
    EXPECT_EQ(s[k].header.stamp_ns, static_cast<TimeNs>(k) * 1'000'000);
    EXPECT_EQ(s[k].header.seq, k + 1);
    EXPECT_EQ(s[k].header.frame_id, "world");
  }
  ASSERT_EQ(wrenches_.size(), 10u);
  EXPECT_EQ(wrenches_[3].force, s[3].value) << "the wrench carries the same signal as force";
  EXPECT_EQ(wrenches_[3].torque, Eigen::Vector3d::Zero());
}

TEST_F(SignalSourceTest, StepSwitchesAtStepTime) {
  const auto s = Run({{"shape", "step"}, {"amplitude", {0, 0, -1.5}}, {"step_time_s", 0.005}});
  EXPECT_EQ(s[4].value.z(), 0.0);
  EXPECT_EQ(s[5].value.z(), -1.5);
}

TEST_F(SignalSourceTest, RampGrowsLinearly) {
  const auto s = Run({{"shape", "ramp"}, {"amplitude", {1, 0, 0}}});
  EXPECT_DOUBLE_EQ(s[9].value.x(), 0.009);
}

TEST_F(SignalSourceTest, NoiseIsSeededAndRepeatable) {
  const json cfg = {{"shape", "noise"}, {"amplitude", {1, 1, 1}}, {"seed", 11}};
  const auto a = Run(cfg, 0.1);
  const auto b = Run(cfg, 0.1);
  ASSERT_EQ(a.size(), 100u);
  double sum = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].value, b[k].value);
    sum += a[k].value.x();
  }
  EXPECT_LT(std::abs(sum / 100.0), 0.35) << "zero-mean noise";
  const auto c = Run({{"shape", "noise"}, {"amplitude", {1, 1, 1}}, {"seed", 12}}, 0.1);
  EXPECT_NE(a[0].value, c[0].value) << "another seed, another sequence";
}

TEST_F(SignalSourceTest, RefusesASineAboveNyquistWithThePointerOfFrequency) {
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {{{"id", "s"}, {"plugin", "signal_source"}, {"config", {{"frequency_hz", 600.0}}}}};
  auto& d = h_.Create(m);
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  const std::string err = d.FindInstance("s")->stats().last_error;
  EXPECT_NE(err.find("/instances/0/config/frequency_hz: a 600 Hz sine is above the Nyquist frequency (500 Hz) of the "
                     "1000 Hz trigger"),
            std::string::npos)
      << err;
}

TEST_F(SignalSourceTest, ConfigSchemaRejectsAWrongShapeBeforeRunning) {
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {{{"id", "s"}, {"plugin", "signal_source"}, {"config", {{"shape", "square"}}}}};
  const auto errors = h_.Errors(m);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pointer, "/instances/0/config/shape");
  EXPECT_EQ(errors[0].message, "expected one of \"sine\", \"step\", \"ramp\", \"constant\", \"noise\", got \"square\"");
}

}  // namespace
}  // namespace rsoi
