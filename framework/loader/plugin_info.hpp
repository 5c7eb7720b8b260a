#pragma once
/// @file
/// What a plugin.json says, and discovery of plugin.json files under the plugin search paths.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/diagnostic.hpp"
#include "rsoi/ports.hpp"

namespace rsoi::framework {

struct PortInfo {
  std::string name;
  PortDirection direction = PortDirection::kInput;
  std::string type;  ///< "rsoi.msg.Wrench/1" or "*"
  std::string units;
  std::string doc;
  bool required = true;  ///< inputs only
};

struct TriggerSpec {
  enum class Kind { kNone, kPeriodic, kOnInput };
  Kind kind = Kind::kNone;
  double rate_hz = 0.0;
  std::string port;
};

struct PluginInfo {
  std::string name;
  std::string version;
  std::string kind;
  std::string description;
  std::filesystem::path manifest_path;  ///< the plugin.json
  std::filesystem::path library_path;   ///< absolute
  bool realtime = false;
  std::vector<PortInfo> ports;
  nlohmann::json config_schema;   ///< {} when the plugin takes no config
  nlohmann::json example_config;  ///< null when absent
  TriggerSpec trigger;

  const PortInfo* FindPort(std::string_view port) const;
  std::vector<std::string> PortNames(std::optional<PortDirection> direction = std::nullopt) const;
};

/// A schema-valid trigger object: {"rate_hz": R} or {"on_input": "port"}.
TriggerSpec ReadTrigger(const nlohmann::json& trigger);

/// Reads and validates one plugin.json (schema, duplicate ports, usable config_schema).
std::optional<PluginInfo> ReadPluginInfo(const std::filesystem::path& plugin_json, Diagnostics& out);

/// Every plugin found under a list of directories. The first directory that provides a plugin
/// name wins; later duplicates are reported as warnings.
class PluginRegistry {
 public:
  /// Searches each directory recursively for files named plugin.json.
  static PluginRegistry Discover(const std::vector<std::filesystem::path>& directories);

  const PluginInfo* Find(std::string_view name) const;
  std::vector<std::string> Names() const;
  const std::map<std::string, PluginInfo>& plugins() const { return plugins_; }
  /// Broken plugin.json files and shadowed duplicates found while searching.
  const Diagnostics& problems() const { return problems_; }
  const std::vector<std::filesystem::path>& searched() const { return searched_; }
  void Add(PluginInfo info);

 private:
  std::map<std::string, PluginInfo> plugins_;
  Diagnostics problems_;
  std::vector<std::filesystem::path> searched_;
};

/// The directories searched by default: `extra` (from --plugin-path and the manifest), then
/// RSOI_PLUGIN_PATH (colon-separated), then <dir of the rsoi binary>/../lib/rsoi/plugins (and
/// ../<install libdir>/rsoi/plugins when that differs).
std::vector<std::filesystem::path> PluginSearchPath(const std::vector<std::filesystem::path>& extra);

/// Where components look for relative data files: `first` (the manifest's directory, if any), the
/// working directory, RSOI_DATA_PATH (colon-separated), <dir of the binary>/../share/rsoi.
std::vector<std::string> DataSearchPath(const std::filesystem::path& first);

/// Where `rsoi run NAME` looks for NAME.json: manifests/ under the working directory (the source
/// tree, run from its root), under each RSOI_DATA_PATH entry, and <dir of the binary>/../share/rsoi
/// (the build tree and the install both have the example manifests there).
std::vector<std::filesystem::path> ManifestSearchPath();

/// The directory holding the running executable.
std::filesystem::path ExecutableDirectory();

}  // namespace rsoi::framework
