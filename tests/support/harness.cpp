#include "harness.hpp"

#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>

namespace rsoi::testing {

namespace fs = std::filesystem;
using nlohmann::json;

std::string CurrentTestName() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return info ? std::string(info->test_suite_name()) + "." + info->name() : "no_test";
}

DeploymentHarness::DeploymentHarness(std::vector<fs::path> plugin_dirs, std::string name)
    : plugin_dirs_(std::move(plugin_dirs)),
      dir_(fs::path(::testing::TempDir()) / ("rsoi_" + std::to_string(getpid()) + "_" + name)) {
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  output_dir_ = (dir_ / "out").string();
}

DeploymentHarness::~DeploymentHarness() {
  taps_.clear();
  deployments_.clear();
}

fs::path DeploymentHarness::Write(const json& manifest) {
  const fs::path file = dir_ / "m.json";
  std::ofstream(file) << manifest.dump(2);
  return file;
}

framework::ValidationOptions DeploymentHarness::Options() const {
  framework::ValidationOptions opts;
  opts.plugin_path = plugin_dirs_;
  opts.search_default_paths = false;
  return opts;
}

framework::Diagnostics DeploymentHarness::Errors(const json& manifest) {
  framework::Diagnostics d;
  EXPECT_FALSE(framework::ValidateManifest(Write(manifest), Options(), d).has_value());
  return d;
}

framework::ValidatedDeployment DeploymentHarness::Validate(const json& manifest) {
  framework::Diagnostics d;
  auto v = framework::ValidateManifest(Write(manifest), Options(), d);
  if (!v) {
    std::string all;
    for (const auto& x : d) all += x.ToString() + "\n";
    ADD_FAILURE() << all;
    throw std::runtime_error("invalid test manifest");
  }
  return std::move(*v);
}

framework::Deployment& DeploymentHarness::Create(const json& manifest) {
  framework::RunOptions ro;
  ro.progress = false;
  return Create(manifest, ro);
}

framework::Deployment& DeploymentHarness::Create(const json& manifest, framework::RunOptions options) {
  if (options.output_dir.empty()) options.output_dir = output_dir_;
  deployments_.push_back(framework::Deployment::Create(Validate(manifest), std::move(options)));
  return *deployments_.back();
}

framework::IntraChannel& DeploymentHarness::Tap(framework::Deployment& d, const std::string& instance,
                                                const std::string& port) {
  framework::Instance* inst = d.FindInstance(instance);
  if (inst == nullptr) throw std::invalid_argument("no instance " + instance);
  auto* out = dynamic_cast<OutputPortBase*>(inst->component().FindPort(port));
  if (out == nullptr) throw std::invalid_argument("no output " + instance + "." + port);
  taps_.push_back(std::make_unique<framework::IntraChannel>(*rsoi::detail::PortAccess::DeclaredType(*out),
                                                            framework::Policy::kQueue, 1'000'000, false));
  rsoi::detail::PortAccess::AddWriter(*out, taps_.back().get());
  return *taps_.back();
}

json DeploymentHarness::Manifest(double duration_s) {
  return json{{"rsoi", 1},
              {"name", "t"},
              {"clock", "sim"},
              {"duration", duration_s},
              {"seed", 3},
              {"instances", json::array()},
              {"connections", json::array()}};
}

}  // namespace rsoi::testing
