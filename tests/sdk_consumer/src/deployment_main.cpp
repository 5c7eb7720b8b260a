// A whole deployment of the consumer's plugin with an installed one, through the SDK's test
// harness alone: manifest text in, a typed tap out, the exit code and the instances' outcomes.
#include <rsoi/rsoi.hpp>
#include <rsoi/testing/deployment.hpp>

#include <cmath>
#include <iostream>

namespace {
int Fail(const std::string& what) {
  std::cerr << "consumer_deployment: " << what << "\n";
  return 1;
}
}  // namespace

int main() {
  const std::string manifest = R"({
    "rsoi": 1, "name": "consumer", "clock": "sim", "duration": 0.1, "seed": 1,
    "instances": [
      {"id": "ramp", "plugin": "signal_source", "trigger": {"rate_hz": 1000},
       "config": {"shape": "ramp", "amplitude": [20.0, -20.0, 0.0]}},
      {"id": "limit", "plugin": "vector_limiter", "trigger": {"rate_hz": 1000}, "config": {"limit": 1.0}}
    ],
    "connections": [{"from": "ramp.vector3", "to": "limit.in"}]
  })";
  rsoi::testing::TestDeploymentOptions options;
  options.plugin_path = {PLUGIN_DIR, INSTALLED_PLUGIN_DIR};
  rsoi::testing::TestDeployment d(manifest, options);
  auto& out = d.TapOutput<rsoi::msg::Vector3>("limit", "out");
  if (const int code = d.Run(); code != 0) return Fail("exit code " + std::to_string(code));
  const auto samples = out.Drain();
  if (samples.size() != 100) return Fail(std::to_string(samples.size()) + " samples, not 100");
  for (const auto& s : samples) {
    if (std::abs(s.value.x()) > 1.0 || std::abs(s.value.y()) > 1.0) return Fail("a sample beyond the limit");
  }
  if (samples.back().value.x() != 1.0 || samples.back().value.y() != -1.0) return Fail("the ramp was not limited");
  if (d.Instance("limit").steps != 100 || d.Instance("limit").errors != 0) return Fail("limit's outcome");
  try {
    (void)d.TapOutput<rsoi::msg::Wrench>("limit", "out");
    return Fail("a tap of the wrong type was accepted");
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()) != "\"limit.out\" writes rsoi.msg.Vector3/1, not rsoi.msg.Wrench/1")
      return Fail(std::string("wrong message: ") + e.what());
  }
  const auto errors = rsoi::testing::TestDeployment::Errors(
      R"({"rsoi": 1, "name": "bad", "clock": "sim", "instances": [{"id": "x", "plugin": "vector_limitr"}]})", options);
  if (errors.empty() || errors[0].find("/instances/0/plugin") == std::string::npos)
    return Fail("an unknown plugin was not refused with its pointer");
  std::cout << "consumer_deployment: 100 samples limited to 1; errors: " << errors[0] << "\n";
  return 0;
}
