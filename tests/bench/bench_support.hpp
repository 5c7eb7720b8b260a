#pragma once
/// @file
/// Helpers shared by the deployment benchmarks: a scratch directory, a manifest of test_relay
/// instances chained r0.out -> r1.in -> ..., and validation plus construction as `rsoi run` does.

#include <stdlib.h>  // mkdtemp

#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/diagnostic.hpp"
#include "exec/deployment.hpp"
#include "manifest/manifest.hpp"

#ifndef RSOI_TEST_PLUGIN_DIR
#error "RSOI_TEST_PLUGIN_DIR must name the directory holding the test plugins"
#endif

namespace rsoi::bench {

/// A fresh directory under the system temp dir, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "rsoi_bench_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error(fmt::format("mkdtemp failed for {}", pattern));
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Writes <dir>/<name>.json: `instances` test_relay instances at rate_hz, r0.out -> r1.in -> ...
inline std::filesystem::path WriteRelayChainManifest(const std::filesystem::path& dir, int instances,
                                                     const std::string& clock, double rate_hz, double duration_s) {
  const std::string name = fmt::format("bench_chain{}_{}", instances, clock);
  nlohmann::json m = {{"rsoi", 1}, {"name", name}, {"clock", clock}, {"duration", duration_s}};
  nlohmann::json insts = nlohmann::json::array();
  nlohmann::json conns = nlohmann::json::array();
  for (int i = 0; i < instances; ++i) {
    const std::string id = fmt::format("r{}", i);
    insts.push_back({{"id", id}, {"plugin", "test_relay"}, {"trigger", {{"rate_hz", rate_hz}}}});
    if (i > 0) conns.push_back({{"from", fmt::format("r{}.out", i - 1)}, {"to", fmt::format("{}.in", id)}});
  }
  m["instances"] = insts;
  m["connections"] = conns;
  const std::filesystem::path path = dir / fmt::format("{}.json", name);
  std::ofstream out(path);
  out << m.dump(2) << "\n";
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", path.string()));
  return path;
}

/// Validates the manifest against the test plugins only and builds the deployment, quietly.
inline std::unique_ptr<framework::Deployment> BuildDeployment(const std::filesystem::path& manifest,
                                                              const std::filesystem::path& output_dir) {
  framework::ValidationOptions vopts;
  vopts.plugin_path = {RSOI_TEST_PLUGIN_DIR};
  vopts.search_default_paths = false;
  framework::Diagnostics diags;
  std::optional<framework::ValidatedDeployment> validated = framework::ValidateManifest(manifest, vopts, diags);
  if (!validated) {
    std::string what = fmt::format("manifest {} is invalid:", manifest.string());
    for (const auto& d : diags) what += fmt::format("\n  {}", d.ToString());
    throw std::runtime_error(what);
  }
  framework::RunOptions ropts;
  ropts.output_dir = output_dir.string();
  ropts.progress = false;
  ropts.write_summary = false;
  return framework::Deployment::Create(std::move(*validated), std::move(ropts));
}

}  // namespace rsoi::bench
