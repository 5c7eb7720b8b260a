#pragma once
/// @file
/// Test harness for whole deployments: write a manifest, validate it against a chosen plugin
/// path, build and run it, and tap any output port to see every sample it writes.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "exec/deployment.hpp"

namespace rsoi::testing {

class DeploymentHarness {
 public:
  /// `plugin_dirs` are the only directories searched.
  DeploymentHarness(std::vector<std::filesystem::path> plugin_dirs, std::string name);
  ~DeploymentHarness();

  /// Validates `manifest` (written to <tmp>/<name>/m.json); test failure and throw if invalid.
  framework::ValidatedDeployment Validate(const nlohmann::json& manifest);
  /// The diagnostics of validating a manifest expected to be invalid.
  framework::Diagnostics Errors(const nlohmann::json& manifest);
  /// Validates and builds; the harness owns the deployment.
  framework::Deployment& Create(const nlohmann::json& manifest);
  /// The same with run options of the test's own (the output directory is the harness's unless set).
  framework::Deployment& Create(const nlohmann::json& manifest, framework::RunOptions options);
  /// A deep queue attached to `instance.port`, receiving every sample written.
  framework::IntraChannel& Tap(framework::Deployment& d, const std::string& instance, const std::string& port);

  const std::string& output_dir() const { return output_dir_; }

  /// A minimal sim manifest skeleton.
  static nlohmann::json Manifest(double duration_s = 0.1);

 private:
  std::filesystem::path Write(const nlohmann::json& manifest);
  framework::ValidationOptions Options() const;
  std::vector<std::filesystem::path> plugin_dirs_;
  std::filesystem::path dir_;
  std::string output_dir_;
  // Taps hold values made by plugin libraries, so they go before the deployments holding those.
  std::vector<std::unique_ptr<framework::Deployment>> deployments_;
  std::vector<std::unique_ptr<framework::IntraChannel>> taps_;
};

/// Every sample in a tap, in order.
template <class T>
std::vector<T> Drain(framework::IntraChannel& tap) {
  std::vector<T> all;
  T v;
  rsoi::detail::SampleInfo info;
  while (tap.Pop(&v, &info)) all.push_back(v);
  return all;
}

/// The current GoogleTest's name, for per-test directories.
std::string CurrentTestName();

}  // namespace rsoi::testing
