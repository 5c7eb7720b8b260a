#pragma once
/// @file
/// What the tests against the simulated dVRK (tests/peers/crtk_psm_peer) share: a scratch
/// directory and a DDS domain per test and process, the peer's and rsoi's command lines, the run
/// summary, and waiting for a line in a log.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.hpp"

namespace rsoi::testing::ros2_peer {

namespace fs = std::filesystem;
using nlohmann::json;

inline const std::string kDir = "tests/integration/ros2/";

inline fs::path Temp(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("rsoi_ros2_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

/// A domain per test and process, so that concurrent runs of the suite do not meet either.
inline int Domain(int test) { return 100 + (test * 7 + static_cast<int>(getpid())) % 120; }

inline std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> Peer(int domain, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {CRTK_PEER, "--domain", std::to_string(domain), "--period-ms", "1"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

inline std::vector<std::string> Rsoi(std::vector<std::string> args) {
  args.insert(args.begin(), RSOI_BINARY);
  return args;
}

inline json Summary(const fs::path& out) {
  std::ifstream in(out / "summary.json");
  return json::parse(in);
}

inline const json& Endpoint(const json& summary, const std::string& port) {
  for (const auto& e : summary.at("ros2").at("endpoints")) {
    if (e.at("port") == port) return e;
  }
  static const json none;
  ADD_FAILURE() << "no ROS 2 endpoint " << port << " in the summary";
  return none;
}

/// Waits (up to `tries` x 50 ms) until the log holds `text`.
inline bool WaitFor(const fs::path& log, const std::string& text, int tries = 200) {
  for (int i = 0; i < tries; ++i) {
    if (Slurp(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace rsoi::testing::ros2_peer
