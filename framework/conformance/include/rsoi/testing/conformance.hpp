#pragma once
/// @file
/// The plugin conformance suite: everything a plugin must satisfy before it goes near a robot.
///
///     auto report = rsoi::testing::RunConformance("build/my_plugin/plugin.json");
///     if (!report.passed()) std::cerr << report.ToText();
///
/// GoogleTest users include rsoi/testing/conformance_gtest.hpp for AssertionResult helpers.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "rsoi/export.hpp"

namespace rsoi::testing {

/// The checks, in the order they run. A check that cannot run because an earlier one failed is
/// reported as skipped.
inline constexpr std::string_view kCheckLoads = "loads";                 // dlopen + ABI version
inline constexpr std::string_view kCheckPluginJson = "plugin_json";      // valid, ports match compiled-in
inline constexpr std::string_view kCheckConfigSchema = "config_schema";  // example accepted, broken refused
inline constexpr std::string_view kCheckLifecycle = "lifecycle";         // full walk, N steps, reconfigure
inline constexpr std::string_view kCheckNoEscape = "no_exception_escapes";
inline constexpr std::string_view kCheckStaleInputs = "stale_inputs";    // absent/stale: safe, finite outputs
inline constexpr std::string_view kCheckNoAllocation = "no_allocation";  // realtime plugins only
inline constexpr std::string_view kCheckInstances = "independent_instances";
inline constexpr std::string_view kCheckUnloads = "unloads";

struct ConformanceCheck {
  std::string name;
  enum class Outcome { kPass, kFail, kSkip } outcome = Outcome::kPass;
  std::string message;  ///< what was found (always set; says exactly what is wrong on failure)
};

struct RSOI_EXPORT ConformanceReport {
  std::string target;       ///< as given
  std::string plugin;       ///< name from plugin.json ("" if it could not be read)
  std::string plugin_json;  ///< path
  std::string library;      ///< path
  std::vector<ConformanceCheck> checks;

  bool passed() const;
  const ConformanceCheck* Find(std::string_view check) const;
  /// Human-readable, one line per check.
  std::string ToText() const;
  /// {"plugin":..., "passed":..., "checks":[{"name","outcome","message"}]}.
  std::string ToJson() const;
};

struct ConformanceOptions {
  int steps = 200;                                 ///< steps per phase of the lifecycle walk
  std::vector<std::filesystem::path> plugin_path;  ///< searched for a plugin given by name
  bool search_default_paths = true;                ///< also RSOI_PLUGIN_PATH and the install
};

/// `target`: a plugin name, a plugin.json, or a plugin library (its plugin.json beside it).
RSOI_EXPORT ConformanceReport RunConformance(const std::string& target, const ConformanceOptions& options = {});

}  // namespace rsoi::testing
