#include "manifest/manifest.hpp"

#include <fmt/format.h>

#include "common/limits.hpp"
#include "common/text.hpp"
#include "rsoi/abi.hpp"
#include "schema/embedded_schemas.hpp"
#include "schema/json_schema.hpp"

namespace rsoi::framework {

namespace fs = std::filesystem;
using nlohmann::json;

const InstanceDecl* Manifest::FindInstance(std::string_view id) const {
  for (const auto& i : instances) {
    if (i.id == id) return &i;
  }
  return nullptr;
}

std::vector<std::string> Manifest::InstanceIds() const {
  std::vector<std::string> ids;
  for (const auto& i : instances) {
    if (std::find(ids.begin(), ids.end(), i.id) == ids.end()) ids.push_back(i.id);
  }
  return ids;
}

std::vector<std::string> Manifest::Processes() const {
  std::vector<std::string> names;
  for (const auto& i : instances) {
    if (!i.process.empty() && std::find(names.begin(), names.end(), i.process) == names.end()) {
      names.push_back(i.process);
    }
  }
  return names;
}

std::string Manifest::ProcessOf(std::string_view id) const {
  const InstanceDecl* d = FindInstance(id);
  return d ? d->process : std::string();
}

const PluginInfo& RuntimePluginInfo() {
  static const PluginInfo info = [] {
    PluginInfo p;
    p.name = "rsoi_runtime";
    p.version = RSOI_SDK_VERSION_STRING;
    p.kind = "runtime";
    p.description = "The runtime itself: accepts mode changes and acknowledges them.";
    p.ports.push_back({"mode_command", PortDirection::kInput, "rsoi.msg.ModeCommand/1", "",
                       "Requests a change of deployment mode.", false});
    p.ports.push_back({"mode_ack", PortDirection::kOutput, "rsoi.msg.ModeAck/1", "",
                       "Acknowledges each mode change once every entering instance is active.", false});
    return p;
  }();
  return info;
}

const PluginInfo& ValidatedDeployment::RuntimePlugin() const { return RuntimePluginInfo(); }

namespace detail {

namespace {
Endpoint ParseEndpoint(const std::string& s) {
  const auto dot = s.find('.');
  return Endpoint{s.substr(0, dot), s.substr(dot + 1)};
}

void ReadQosEnd(const json& j, QosEnd& end) {
  if (j.contains("reliability")) {
    end.reliability = j.at("reliability") == "best_effort" ? Reliability::kBestEffort : Reliability::kReliable;
  }
  if (j.contains("durability")) {
    end.durability = j.at("durability") == "transient_local" ? Durability::kTransientLocal : Durability::kVolatile;
  }
  if (j.contains("deadline")) end.deadline_s = j.at("deadline").get<double>();
  if (j.contains("liveliness_lease")) end.liveliness_lease_s = j.at("liveliness_lease").get<double>();
}

QosDecl ReadQos(const json& j, std::size_t default_history) {
  QosDecl q;
  q.history = default_history;
  if (!j.is_object()) return q;
  ReadQosEnd(j, q.writer);
  q.reader = q.writer;
  if (j.contains("writer")) ReadQosEnd(j.at("writer"), q.writer);
  if (j.contains("reader")) ReadQosEnd(j.at("reader"), q.reader);
  if (j.contains("history")) q.history = j.at("history").get<std::size_t>();
  return q;
}
}  // namespace

Manifest ReadModel(const json& doc, const fs::path& path, const std::string& file) {
  Manifest m;
  m.path = path;
  m.file = file;
  m.name = doc.at("name").get<std::string>();
  m.description = doc.value("description", "");
  m.clock = doc.value("clock", "sim") == "real" ? ClockKind::kReal : ClockKind::kSim;
  if (doc.contains("duration")) m.duration_s = doc.at("duration").get<double>();
  m.seed = doc.value("seed", std::uint64_t{0});
  m.domain_id = doc.value("domain_id", 0);
  m.domain_id_given = doc.contains("domain_id");
  m.partition = doc.value("partition", "rsoi." + m.name);
  const fs::path base = path.parent_path();
  for (const auto& p : doc.value("plugin_path", json::array())) {
    m.plugin_path.push_back((base / p.get<std::string>()).lexically_normal());
  }
  const auto& instances = doc.at("instances");
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const auto& j = instances[i];
    InstanceDecl d;
    d.index = i;
    d.id = j.at("id").get<std::string>();
    d.plugin = j.at("plugin").get<std::string>();
    d.description = j.value("description", "");
    d.process = j.value("process", "");
    d.critical = j.value("critical", false);
    d.config = j.value("config", json::object());
    d.config_given = j.contains("config");
    if (j.contains("trigger")) d.trigger = ReadTrigger(j.at("trigger"));
    const json inputs = j.value("inputs", json::object());
    for (const auto& [port, settings] : inputs.items()) {
      if (settings.value("remote_input", false)) d.remote_inputs.push_back(port);
    }
    m.instances.push_back(std::move(d));
  }
  const auto connections = doc.value("connections", json::array());
  for (std::size_t i = 0; i < connections.size(); ++i) {
    const auto& j = connections[i];
    ConnectionDecl c;
    c.index = i;
    c.from = ParseEndpoint(j.at("from").get<std::string>());
    c.to = ParseEndpoint(j.at("to").get<std::string>());
    c.policy = j.value("policy", "latest") == "queue" ? Policy::kQueue : Policy::kLatest;
    c.depth = j.value("depth", c.policy == Policy::kQueue ? std::size_t{16} : std::size_t{1});
    c.transport = j.value("transport", "intra") == "dds" ? Transport::kDds : Transport::kIntra;
    c.topic = j.value("topic", "");
    c.qos = j.value("qos", json());
    c.qos_spec = ReadQos(c.qos, c.policy == Policy::kQueue ? c.depth : 1);
    c.delay = j.value("delay", 0) == 1;
    c.max_age_s = j.value("max_age", 0.0);
    m.connections.push_back(std::move(c));
  }
  if (doc.contains("modes")) {
    const auto& j = doc.at("modes");
    m.modes.present = true;
    m.modes.initial = j.at("initial").get<std::string>();
    for (const auto& item : j.at("sets").items()) {
      m.modes.sets[item.key()] = item.value().get<std::vector<std::string>>();
    }
    const auto schedule = j.value("schedule", json::array());
    for (std::size_t i = 0; i < schedule.size(); ++i) {
      m.modes.schedule.push_back({i, schedule[i].at("at").get<double>(), schedule[i].at("mode").get<std::string>()});
    }
  }
  if (doc.contains("outputs")) m.output_dir = doc.at("outputs").value("dir", "");
  if (doc.contains("record")) {
    const auto& j = doc.at("record");
    m.record.present = true;
    m.record.file = j.at("file").get<std::string>();
    for (const auto& p : j.value("ports", json::array())) m.record.ports.push_back(ParseEndpoint(p.get<std::string>()));
    m.record.compression = j.value("compression", "zstd");
    m.record.chunk_kib = j.value("chunk_kib", std::uint64_t{4096});
    m.record.queue_depth = j.value("queue_depth", std::size_t{0});
    m.record.critical = j.value("critical", false);
  }
  if (doc.contains("security")) {
    const auto& j = doc.at("security");
    m.security.present = true;
    m.security.identity_ca = j.value("identity_ca", "");
    m.security.permissions_ca = j.value("permissions_ca", "");
    m.security.governance = j.value("governance", "");
    const json processes = j.value("processes", json::object());
    for (const auto& [name, p] : processes.items()) {
      m.security.processes[name] = {p.value("certificate", ""), p.value("private_key", ""), p.value("permissions", "")};
    }
  }
  const auto ros2 = doc.value("ros2", json::array());
  for (std::size_t i = 0; i < ros2.size(); ++i) {
    const auto& j = ros2[i];
    Ros2EndpointDecl e;
    e.index = i;
    e.port = ParseEndpoint(j.at("port").get<std::string>());
    e.topic = j.at("topic").get<std::string>();
    const json qos = j.value("qos", json("default"));
    if (qos.is_string()) {
      e.qos_profile = qos.get<std::string>();
      e.qos = Ros2QosProfile(e.qos_profile).value_or(QosDecl{});
    } else {
      // Explicit policies start from the default profile.
      e.qos_given_as_object = true;
      e.qos = *Ros2QosProfile("default");
      ReadQosEnd(qos, e.qos.writer);
      e.qos.reader = e.qos.writer;
      if (qos.contains("history")) e.qos.history = qos.at("history").get<std::size_t>();
    }
    e.max_age_s = j.value("max_age", 0.0);
    m.ros2.push_back(std::move(e));
  }
  return m;
}

}  // namespace detail

std::optional<QosDecl> Ros2QosProfile(std::string_view name) {
  QosDecl q;
  if (name == "default") {
    q.history = 10;
  } else if (name == "sensor_data") {
    q.history = 5;
    q.writer.reliability = Reliability::kBestEffort;
  } else if (name == "latched") {
    q.history = 1;
    q.writer.durability = Durability::kTransientLocal;
  } else {
    return std::nullopt;
  }
  q.reader = q.writer;
  return q;
}

std::optional<ValidatedDeployment> ValidateManifest(const fs::path& path, const ValidationOptions& options,
                                                    Diagnostics& out) {
  const std::string file = path.string();
  // Stage 1: syntax.
  auto doc = ReadJsonFile(path, file, out);
  if (!doc) return std::nullopt;
  // Before the schema, which would check each of them.
  if (const auto it = doc->find("instances"); it != doc->end() && it->is_array() && it->size() > kMaxInstances) {
    out.push_back(Error(file, "/instances",
                        fmt::format("{} instances, over the limit of {} (kMaxInstances in {}; raise it there)",
                                    it->size(), kMaxInstances, kLimitsFile)));
    return std::nullopt;
  }
  // Stage 2: the manifest schema (unknown keys rejected).
  static const SchemaValidator schema(json::parse(kManifestSchemaText));
  if (!schema.Validate(*doc, file, "", out)) return std::nullopt;
  Manifest manifest = detail::ReadModel(*doc, fs::absolute(path), file);
  for (auto& inst : manifest.instances) {
    const auto it = options.config_overrides.find(inst.plugin);
    if (it == options.config_overrides.end()) continue;
    inst.config.update(it->second);
    inst.config_given = true;
  }

  std::vector<fs::path> dirs = options.plugin_path;
  dirs.insert(dirs.end(), manifest.plugin_path.begin(), manifest.plugin_path.end());
  PluginRegistry registry = PluginRegistry::Discover(options.search_default_paths ? PluginSearchPath(dirs) : dirs);
  // Stage 2b (instance configs) and stage 3 (graph semantics).
  return detail::CheckSemantics(std::move(manifest), std::move(registry), options, out);
}

}  // namespace rsoi::framework
