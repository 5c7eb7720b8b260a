#pragma once
/// @file
/// What the whole-program tests of split deployments share: `rsoi run` children (optionally
/// behind a command prefix such as `ip netns exec NS env CYCLONEDDS_URI=...`), scratch
/// directories, partitions of their own, and reading a process's summary.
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

namespace rsoi::testing {

inline std::filesystem::path Temp(const std::string& name) {
  const std::filesystem::path p =
      std::filesystem::path(::testing::TempDir()) / ("rsoi_mp_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

inline std::string Partition(const std::string& test) { return "test." + test + "." + std::to_string(getpid()); }

/// One `rsoi run` child; stdout and stderr go to `log`. `prefix` runs before rsoi (argv, full paths).
class RsoiProcess : public ChildProcess {
 public:
  RsoiProcess(const std::vector<std::string>& args, const std::filesystem::path& log,
              const std::vector<std::string>& prefix = {})
      : ChildProcess(Argv(args, prefix), log) {}

 private:
  static std::vector<std::string> Argv(const std::vector<std::string>& args, const std::vector<std::string>& prefix) {
    std::vector<std::string> all = prefix;
    all.insert(all.end(), {RSOI_BINARY, "run"});
    all.insert(all.end(), args.begin(), args.end());
    all.insert(all.end(), {"--plugin-path", RSOI_TEST_PLUGIN_DIR});
    return all;
  }
};

inline nlohmann::json Summary(const std::filesystem::path& out) {
  std::ifstream in(out / "summary.json");
  return nlohmann::json::parse(in);
}

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void Sleep(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// Waits up to `seconds` for `path` to exist (an rsoi run makes its output directory once its
/// signal handlers are in place and it starts configuring). Returns whether it does.
inline bool WaitFor(const std::filesystem::path& path, double seconds) {
  for (double t = 0; t < seconds; t += 0.02) {
    if (std::filesystem::exists(path)) return true;
    Sleep(0.02);
  }
  return std::filesystem::exists(path);
}

/// The summary's entry of the connection into `to` (instance.port).
inline const nlohmann::json& Connection(const nlohmann::json& summary, const std::string& to) {
  for (const auto& c : summary["connections"]) {
    if (c["to"] == to) return c;
  }
  static const nlohmann::json none;
  ADD_FAILURE() << "no connection to " << to;
  return none;
}

}  // namespace rsoi::testing
