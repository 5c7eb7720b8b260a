// The palpation demo with its slave a dVRK PSM on ROS 2 (manifests/palpation_dvrk.json),
// shortened to a 4 x 4 raster over the lump (palpation_dvrk_short.json, about half a minute of
// real clock), against the simulated dVRK (tests/peers/crtk_psm_peer) on a domain of its own.
// What is judged does not depend on how punctually a loaded machine runs the 1 kHz loop: whether
// the map finds the lump (TPR, PPV, centroid from lump_evaluation's metrics.json), the order of
// the arm's state changes in the peer's log, and - after the peer is killed - the order of events
// in runtime time recorded by the run itself (no set-point to the arm once its measurement is
// stale; no controller command later than its input's max_age after the arm's last fresh
// measurement). No wall-clock figure is compared with a threshold.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "peer_test_support.hpp"

namespace {

using namespace rsoi::testing::ros2_peer;  // NOLINT
using rsoi::testing::ChildProcess;

const std::string kManifest = kDir + "palpation_dvrk_short.json";

/// max_age of the controller's slave_cp input in the manifest.
constexpr double kSlaveCpMaxAge = 0.02;

/// The columns stamp_s and `column` of a csv_sink file, as (stamp, cell) rows.
std::vector<std::pair<double, std::string>> Column(const fs::path& csv, const std::string& column) {
  std::istringstream in(Slurp(csv));
  std::string line;
  std::vector<std::pair<double, std::string>> rows;
  if (!std::getline(in, line)) return rows;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream s(l);
    for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
    return cells;
  };
  const auto names = split(line);
  const auto stamp = std::find(names.begin(), names.end(), "stamp_s") - names.begin();
  const auto want = std::find(names.begin(), names.end(), column) - names.begin();
  if (stamp == static_cast<long>(names.size()) || want == static_cast<long>(names.size())) {
    ADD_FAILURE() << csv << " has no column stamp_s or " << column << ": " << line;
    return rows;
  }
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (static_cast<long>(cells.size()) <= std::max(stamp, want)) continue;
    rows.emplace_back(std::stod(cells[static_cast<std::size_t>(stamp)]), cells[static_cast<std::size_t>(want)]);
  }
  return rows;
}

bool IsFault(std::string state) {
  std::transform(state.begin(), state.end(), state.begin(), [](unsigned char c) { return std::tolower(c); });
  return state.find("fault") != std::string::npos;
}

void PrintRun(const char* what, const json& s) {
  for (const auto& g : s.at("rate_groups")) {
    std::printf("%s: rate group %.0f Hz: %llu ticks, %llu deadline misses\n", what, g.at("rate_hz").get<double>(),
                static_cast<unsigned long long>(g.at("ticks").get<std::uint64_t>()),
                static_cast<unsigned long long>(g.at("deadline_misses").get<std::uint64_t>()));
  }
  for (const auto& e : s.at("ros2").at("endpoints")) {
    if (e.at("direction") == "publish") {
      std::printf("%s: %s -> %s: %llu written, %llu dropped (hand-off queue of %u)\n", what,
                  e.at("port").get<std::string>().c_str(), e.at("topic").get<std::string>().c_str(),
                  static_cast<unsigned long long>(e.at("written").get<std::uint64_t>()),
                  static_cast<unsigned long long>(e.at("queue_drops").get<std::uint64_t>()),
                  e.at("queue_slots").get<unsigned>());
    }
  }
}

TEST(Ros2PalpationDvrk, TheShortenedDemoFindsTheLumpThroughTheSimulatedDvrkAndEnablesThenDisablesIt) {
  const fs::path out = Temp("palpation");
  const int domain = Domain(11);
  ChildProcess peer(Peer(domain), out / "peer.log");
  ASSERT_TRUE(WaitFor(out / "peer.log", "operating_state DISABLED")) << Slurp(out / "peer.log");
  const auto t0 = std::chrono::steady_clock::now();
  ChildProcess rsoi(
      Rsoi({"run", kManifest, "--out", (out / "run").string(), "--domain-id", std::to_string(domain), "-q"}),
      out / "rsoi.log");
  ASSERT_EQ(rsoi.Wait(), 0) << Slurp(out / "rsoi.log");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  peer.Signal(SIGTERM);
  ASSERT_EQ(peer.Wait(), 0);

  const std::string log = Slurp(out / "peer.log");
  const auto enable = log.find("state_command enable");
  const auto enabled = log.find("operating_state ENABLED");
  const auto disable = log.find("state_command disable");
  ASSERT_NE(enable, std::string::npos) << log;
  ASSERT_NE(enabled, std::string::npos) << log;
  ASSERT_NE(disable, std::string::npos) << log;
  EXPECT_LT(enable, enabled);
  EXPECT_LT(enabled, disable);
  EXPECT_NE(log.find("operating_state DISABLED", disable), std::string::npos) << "disabled at the end\n" << log;

  const json s = Summary(out / "run");
  EXPECT_EQ(s.at("stop_reason"), "completed");
  const json& cp = Endpoint(s, "slave.arm_measured_cp");
  EXPECT_EQ(cp.at("matched_publishers"), 1);
  EXPECT_EQ(cp.at("undecodable"), 0);
  const json& servo = Endpoint(s, "slave.arm_servo_cp");
  EXPECT_EQ(servo.at("matched_subscribers"), 1);
  EXPECT_EQ(servo.at("write_errors"), 0);
  PrintRun("palpation", s);

  const json m = json::parse(Slurp(out / "run" / "metrics.json"));
  std::printf("palpation_dvrk_short: TPR %.3f, PPV %.3f, centroid error %.2f mm, %d palpations, %.1f s wall\n",
              m.at("tpr").get<double>(), m.at("ppv").get<double>(), m.at("centroid_error_m").get<double>() * 1e3,
              m.at("palpations").get<int>(), wall_s);
  RecordProperty("tpr", std::to_string(m.at("tpr").get<double>()));
  RecordProperty("ppv", std::to_string(m.at("ppv").get<double>()));
  // 3 for the local frame and the 4 x 4 raster; on a starved loop the hand may take the
  // coupling's push for contact in the air now and then, and that palpation is not made.
  EXPECT_GE(m.at("palpations").get<int>(), 14) << "most of the 19 palpations";
  EXPECT_GE(m.at("tpr").get<double>(), 0.8);
  EXPECT_GE(m.at("ppv").get<double>(), 0.8);
  EXPECT_LE(m.at("centroid_error_m").get<double>(), 0.005);
}

TEST(Ros2PalpationDvrk, KillingTheArmMidRunMakesTheControllerHoldWithinItsInputsDeadline) {
  const fs::path out = Temp("palpation_kill");
  const int domain = Domain(12);
  auto peer = std::make_unique<ChildProcess>(Peer(domain), out / "peer.log");
  ASSERT_TRUE(WaitFor(out / "peer.log", "operating_state DISABLED"));
  ChildProcess rsoi(Rsoi({"run", kManifest, "--duration", "10", "--out", (out / "run").string(), "--domain-id",
                          std::to_string(domain)}),
                    out / "rsoi.log");
  ASSERT_TRUE(WaitFor(out / "peer.log", "operating_state ENABLED", 600)) << Slurp(out / "rsoi.log");
  // The operator is moving the master (registration moves): the controller is commanding.
  std::this_thread::sleep_for(std::chrono::seconds(3));
  peer->Signal(SIGKILL);  // no disable, no goodbye: the arm is simply gone
  peer.reset();
  ASSERT_EQ(rsoi.Wait(), 0) << Slurp(out / "rsoi.log");

  // Counted in the summary: the arm's measurement went stale, then the controller's input.
  const json s = Summary(out / "run");
  PrintRun("kill", s);
  EXPECT_GE(Endpoint(s, "slave.arm_measured_cp").at("stale_events").get<int>(), 1);
  int controller_stale = 0;
  for (const auto& c : s.at("connections")) {
    if (c.at("to") == "controller.slave_cp") controller_stale = c.at("stale_events");
  }
  EXPECT_GE(controller_stale, 1);
  const std::string log = Slurp(out / "rsoi.log");
  EXPECT_NE(log.find("[controller] position inputs stale or absent"), std::string::npos) << log;
  // Once at the kill; on a loaded machine also when the arm's samples were late by more than
  // max_age before it, so the count is not fixed.
  EXPECT_NE(log.find("[slave] the arm's measured_cp went stale "), std::string::npos) << log;

  // In runtime time, from what the run recorded: the last tick with a fresh arm measurement ...
  const auto state = Column(out / "run" / "slave_operating_state.csv", "state");
  ASSERT_FALSE(state.empty());
  ASSERT_TRUE(IsFault(state.back().second)) << "the arm is gone at the end: " << state.back().second;
  auto last_fresh = std::find_if(state.rbegin(), state.rend(), [](const auto& r) { return !IsFault(r.second); });
  ASSERT_NE(last_fresh, state.rend()) << "the arm was never fresh";
  const double t_fresh = last_fresh->first;
  const double t_fault = last_fresh.base()->first;  // the row after it (the last row is FAULT)
  // ... after which crtk_arm sent the arm no set-point (its command holds: nothing new), ...
  const auto setpoints = Column(out / "run" / "arm_servo_cp.csv", "position.x");
  ASSERT_FALSE(setpoints.empty()) << "the arm was commanded while it was there";
  EXPECT_LE(setpoints.back().first, t_fresh + 1e-9);
  // ... and the controller stopped commanding within its input's deadline (max_age after the
  // last fresh measurement it was given, plus the one-tick delay of that connection).
  const auto commands = Column(out / "run" / "controller_slave_servo_cp.csv", "position.x");
  ASSERT_FALSE(commands.empty());
  EXPECT_LE(commands.back().first, t_fresh + kSlaveCpMaxAge + 0.001 + 1e-9);
  EXPECT_GT(commands.size(), 1000u) << "it commanded before the kill";
  std::printf(
      "kill: last fresh measurement t=%.4f s, FAULT from t=%.4f s, last arm set-point t=%.4f s, last "
      "controller command t=%.4f s (%.1f ms after the last fresh measurement)\n",
      t_fresh, t_fault, setpoints.back().first, commands.back().first, (commands.back().first - t_fresh) * 1e3);
}

}  // namespace
