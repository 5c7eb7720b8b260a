#pragma once
// The simulated testbed for the controller plugins' tests: a master sim_arm held by a "hand" (its
// own servo_cp PD toward a parked target, 800 N/m and 10 N s/m like the scripted operator's), the
// controller under test, a slave sim_arm over the prostate phantom, the force sensor and, for
// Controller II, an estimator (rls_kelvin_voigt unless named). The soft hill's top is at (-0.035, 0, -0.010).
#include <string>

#include <nlohmann/json.hpp>

namespace rsoi::testing::teleop {

using nlohmann::json;

inline json Testbed(const std::string& plugin, const json& controller_config, std::vector<double> target,
                    double duration_s, const std::string& estimator = "rls_kelvin_voigt") {
  json m = {{"rsoi", 1}, {"name", "teleop_testbed"}, {"clock", "sim"}, {"duration", duration_s}, {"seed", 3}};
  const std::vector<double> start = {-0.035, 0.0, 0.0};
  m["instances"] = {
      {{"id", "target"}, {"plugin", "mock_robot"}, {"config", {{"initial_position", target}}}},
      {{"id", "master"},
       {"plugin", "sim_arm"},
       {"config", {{"mass_kg", 0.075}, {"kp_n_per_m", 800}, {"kd_ns_per_m", 10}, {"initial_position", start}}}},
      {{"id", "slave"}, {"plugin", "sim_arm"}, {"config", {{"initial_position", start}}}},
      {{"id", "phantom"}, {"plugin", "tissue_phantom"}, {"config", {{"origin_m", {-0.07, -0.06, -0.04}}}}},
      {{"id", "sensor"}, {"plugin", "force_sensor"}, {"config", json::object()}},
      {{"id", "ctl"}, {"plugin", plugin}, {"config", controller_config}}};
  m["connections"] = {{{"from", "target.measured_cp"}, {"to", "master.servo_cp"}},
                      {{"from", "master.measured_cp"}, {"to", "ctl.master_cp"}, {"max_age", 0.005}},
                      {{"from", "master.measured_cv"}, {"to", "ctl.master_cv"}, {"max_age", 0.005}},
                      {{"from", "slave.measured_cp"}, {"to", "ctl.slave_cp"}, {"delay", 1}, {"max_age", 0.005}},
                      {{"from", "slave.measured_cv"}, {"to", "ctl.slave_cv"}, {"delay", 1}, {"max_age", 0.005}},
                      {{"from", "sensor.wrench"}, {"to", "ctl.slave_wrench"}, {"delay", 1}, {"max_age", 0.005}},
                      {{"from", "ctl.slave_servo_cf"}, {"to", "slave.servo_cf"}, {"max_age", 0.005}},
                      {{"from", "ctl.master_servo_cf"}, {"to", "master.servo_cf"}, {"delay", 1}, {"max_age", 0.005}},
                      {{"from", "slave.measured_cp"}, {"to", "phantom.tool_pose"}, {"max_age", 0.005}},
                      {{"from", "slave.measured_cv"}, {"to", "phantom.tool_twist"}, {"max_age", 0.005}},
                      {{"from", "phantom.wrench"}, {"to", "slave.external_wrench"}, {"delay", 1}},
                      {{"from", "phantom.wrench"}, {"to", "sensor.truth"}},
                      {{"from", "slave.measured_cp"}, {"to", "sensor.tool_pose"}, {"max_age", 0.005}}};
  if (plugin == "model_based") {
    m["instances"].push_back({{"id", "estimator"}, {"plugin", estimator}, {"config", json::object()}});
    for (const char* c : {"slave.measured_cp:estimator.position", "slave.measured_cv:estimator.velocity",
                          "sensor.wrench:estimator.force", "sensor.contact:estimator.contact"}) {
      const std::string s = c;
      const auto colon = s.find(':');
      m["connections"].push_back({{"from", s.substr(0, colon)}, {"to", s.substr(colon + 1)}, {"max_age", 0.005}});
    }
    m["connections"].push_back(
        {{"from", "estimator.estimate"}, {"to", "ctl.environment"}, {"delay", 1}, {"max_age", 0.005}});
  }
  return m;
}

}  // namespace rsoi::testing::teleop
