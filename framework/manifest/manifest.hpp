#pragma once
/// @file
/// The deployment manifest model and its three-stage validation (DESIGN §5): JSON syntax, JSON
/// Schema (manifest and each instance's config against its plugin's config_schema), and graph
/// semantics. Nothing here runs plugin code.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/diagnostic.hpp"
#include "loader/plugin_info.hpp"

namespace rsoi::framework {

/// The instance id under which the runtime itself offers ports (mode_command, mode_ack).
inline constexpr std::string_view kRuntimeInstanceId = "runtime";

struct Endpoint {
  std::string instance;
  std::string port;
  std::string ToString() const { return instance + "." + port; }
};

struct InstanceDecl {
  std::size_t index = 0;  ///< position in /instances
  std::string id;
  std::string plugin;
  std::string description;
  std::string process;
  bool critical = false;
  nlohmann::json config = nlohmann::json::object();  ///< with the config_schema defaults filled in
  bool config_given = false;                         ///< the manifest has a "config" key
  std::optional<TriggerSpec> trigger;                ///< as written in the manifest
  /// Inputs marked `"inputs": {"<port>": {"remote_input": true}}`: written by live-view clients.
  std::vector<std::string> remote_inputs;
  std::string Pointer() const { return "/instances/" + std::to_string(index); }
};

enum class Policy { kLatest, kQueue };
enum class Transport { kIntra, kDds };
enum class ClockKind { kSim, kReal };
enum class Reliability { kReliable, kBestEffort };
enum class Durability { kVolatile, kTransientLocal };

/// The QoS of one end of a dds connection (what a writer offers or a reader requests).
struct QosEnd {
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  double deadline_s = 0.0;          ///< 0: none (infinite)
  double liveliness_lease_s = 0.0;  ///< 0: none (infinite)
  bool operator==(const QosEnd&) const = default;
};

/// A dds connection's QoS, resolved: the connection's keys apply to both ends, "writer" and
/// "reader" override them per end.
struct QosDecl {
  QosEnd writer;
  QosEnd reader;
  std::size_t history = 1;  ///< keep-last depth
};

struct ConnectionDecl {
  std::size_t index = 0;  ///< position in /connections
  Endpoint from;
  Endpoint to;
  Policy policy = Policy::kLatest;
  std::size_t depth = 1;
  Transport transport = Transport::kIntra;
  std::string topic;
  nlohmann::json qos;  ///< as written (null when absent)
  QosDecl qos_spec;    ///< resolved, with defaults
  bool delay = false;
  double max_age_s = 0.0;  ///< 0: no limit
  std::string Pointer() const { return "/connections/" + std::to_string(index); }
  std::string Label() const { return from.ToString() + " -> " + to.ToString(); }
};

struct ModeChange {
  std::size_t index = 0;
  double at_s = 0.0;
  std::string mode;
};

struct ModesDecl {
  bool present = false;
  std::string initial;
  std::map<std::string, std::vector<std::string>> sets;
  std::vector<ModeChange> schedule;
};

/// `record`: port streams to MCAP (rsoi run --record FILE records too).
struct RecordDecl {
  bool present = false;
  std::string file;             ///< relative to the output directory
  std::vector<Endpoint> ports;  ///< empty: every output port that feeds a connection
  std::string compression = "zstd";
  std::uint64_t chunk_kib = 4096;
  std::size_t queue_depth = 0;  ///< 0: two seconds of the port's writes
  bool critical = false;
};

/// `security`: DDS Security files, as written (resolved by framework/security against --security
/// DIR or the data search path; "" : the default of `rsoi security init`'s layout).
struct SecurityProcessDecl {
  std::string certificate;
  std::string private_key;
  std::string permissions;
};
struct SecurityDecl {
  bool present = false;
  std::string identity_ca;
  std::string permissions_ca;
  std::string governance;
  std::map<std::string, SecurityProcessDecl> processes;
};

/// One entry of `ros2`: a port on a ROS 2 topic that has no RSOI peer. The direction is the
/// port's: an output is published, an input subscribed.
struct Ros2EndpointDecl {
  std::size_t index = 0;  ///< position in /ros2
  Endpoint port;
  std::string topic;        ///< as written ("/PSM1/measured_cp"; a relative name resolves against "/")
  std::string qos_profile;  ///< "default", "sensor_data", "latched" (as written), or "" when explicit
  bool qos_given_as_object = false;
  QosDecl qos;             ///< resolved (writer and reader ends equal)
  double max_age_s = 0.0;  ///< subscriptions: 0 = no limit
  std::string Pointer() const { return "/ros2/" + std::to_string(index); }
  /// The fully qualified ROS name ("/" + a relative one).
  std::string RosName() const { return !topic.empty() && topic[0] == '/' ? topic : "/" + topic; }
};

/// A ROS 2 QoS profile by name (rmw/qos_profiles.h), or nullopt for an unknown name.
std::optional<QosDecl> Ros2QosProfile(std::string_view name);

struct Manifest {
  std::filesystem::path path;
  std::string file;  ///< how messages name it (as given on the command line)
  std::string name;
  std::string description;
  ClockKind clock = ClockKind::kSim;
  std::optional<double> duration_s;
  std::uint64_t seed = 0;
  int domain_id = 0;                               ///< DDS domain of the dds connections
  bool domain_id_given = false;                    ///< the manifest sets "domain_id"
  std::string partition;                           ///< DDS partition; "rsoi.<name>" unless given
  std::vector<std::filesystem::path> plugin_path;  ///< resolved against the manifest's directory
  std::vector<InstanceDecl> instances;
  std::vector<ConnectionDecl> connections;
  ModesDecl modes;
  std::string output_dir;  ///< "" when unset
  RecordDecl record;
  std::vector<Ros2EndpointDecl> ros2;
  SecurityDecl security;

  const InstanceDecl* FindInstance(std::string_view id) const;
  std::vector<std::string> InstanceIds() const;
  /// The distinct non-empty `process` names, in order of first appearance.
  std::vector<std::string> Processes() const;
  /// The process that runs an instance ("" for the default process; the runtime's ports are in
  /// every process, so "runtime" has none and is local to its peer).
  std::string ProcessOf(std::string_view id) const;
};

/// A manifest that passed all three stages, with everything the runtime needs resolved.
/// A manifest that passed every stage. Move-only: plugin_of points into registry's nodes (a
/// std::map, whose nodes a move keeps and a copy would not), so a copy would point into the
/// original and dangle once it is gone.
struct ValidatedDeployment {
  ValidatedDeployment() = default;
  ValidatedDeployment(const ValidatedDeployment&) = delete;
  ValidatedDeployment& operator=(const ValidatedDeployment&) = delete;
  ValidatedDeployment(ValidatedDeployment&&) noexcept = default;
  ValidatedDeployment& operator=(ValidatedDeployment&&) noexcept = default;

  Manifest manifest;
  PluginRegistry registry;
  std::vector<const PluginInfo*> plugin_of;  ///< per instance, same order as manifest.instances
  std::vector<TriggerSpec> trigger_of;       ///< effective trigger per instance
  std::string start_mode;                    ///< "" without modes
  Diagnostics warnings;
  const PluginInfo& RuntimePlugin() const;
};

struct ValidationOptions {
  std::vector<std::filesystem::path> plugin_path;  ///< from --plugin-path, searched first
  std::optional<std::string> mode;                 ///< --mode
  std::optional<double> duration_s;                ///< --duration
  bool search_default_paths = true;
  /// Plugin name -> keys set in the config of every instance of that plugin, before the configs
  /// are checked (`rsoi replay FILE M`: {"mcap_player": {"file": FILE}}).
  std::map<std::string, nlohmann::json> config_overrides;
};

/// Runs the three stages. Returns nullopt (and errors in `out`) if any stage fails.
std::optional<ValidatedDeployment> ValidateManifest(const std::filesystem::path& path, const ValidationOptions& options,
                                                    Diagnostics& out);

/// The built-in description of the runtime's own ports.
const PluginInfo& RuntimePluginInfo();

namespace detail {
/// Stage 2b and 3, on a parsed and schema-valid document (exposed for tests).
std::optional<ValidatedDeployment> CheckSemantics(Manifest manifest, PluginRegistry registry,
                                                  const ValidationOptions& options, Diagnostics& out);
/// Stage 3 of the `ros2` section (ros2_semantics.cpp); `connected_inputs`: every input a
/// connection feeds.
void CheckRos2Endpoints(const Manifest& m, const std::vector<const PluginInfo*>& plugin_of,
                        const std::set<std::string>& connected_inputs, Diagnostics& out);
/// Stage 3 of every instance's `"inputs": {"<port>": {"remote_input": true}}` (ros2_semantics.cpp):
/// an input of the instance, fed by no connection or ROS 2 subscription, of a type with a
/// one-part ROS 2 mapping (live-view clients publish its CDR).
void CheckRemoteInputs(const Manifest& m, const std::vector<const PluginInfo*>& plugin_of,
                       const std::set<std::string>& fed_inputs, Diagnostics& out);
Manifest ReadModel(const nlohmann::json& doc, const std::filesystem::path& path, const std::string& file);
}  // namespace detail

}  // namespace rsoi::framework
