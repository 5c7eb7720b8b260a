#pragma once
// The bridge tests' fixture: a deployment harness, a free port, and a deployment run on a thread
// of its own (its activation waits for the peers the test then starts).
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "peer.hpp"

namespace rsoi {

using igtl_test::Child;
using igtl_test::Count;
using nlohmann::json;
namespace fs = std::filesystem;

inline const std::string kExamples = RSOI_IGTL_EXAMPLES;

class BridgeTest : public ::testing::Test {
 protected:
  json Bridge(json config) {
    config["port"] = port_;
    return {{"id", "bridge"}, {"plugin", "openigtlink"}, {"config", config}};
  }
  // Runs `d` on a thread of its own (activation blocks until the peers are there).
  void Start(framework::Deployment& d) {
    runner_ = std::thread([&d, this] { exit_ = d.Run(); });
    // A hang guard, not a timing check: under the sanitizers and a loaded machine, loading and
    // configuring the palpation demo before the bridge listens has taken more than 20 s.
    ASSERT_TRUE(igtl_test::WaitListening(port_, 120.0)) << "the bridge never listened on " << port_;
  }
  framework::ExitCode Join() {
    if (runner_.joinable()) runner_.join();
    return exit_;
  }
  json Counters() const {
    std::ifstream in(fs::path(h_.output_dir()) / "openigtlink_bridge.json");
    return json::parse(in);
  }
  fs::path Log(const std::string& name) const {
    fs::create_directories(h_.output_dir());
    return fs::path(h_.output_dir()) / (name + ".log");
  }
  std::string Host() const { return "127.0.0.1"; }
  std::string Port() const { return std::to_string(port_); }

  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR, RSOI_TEST_PLUGIN_DIR, RSOI_SCENE_PLUGIN_DIR},
                                testing::CurrentTestName()};
  int port_ = igtl_test::FreePort();
  std::thread runner_;
  framework::ExitCode exit_ = framework::ExitCode::kSetup;
};

}  // namespace rsoi
