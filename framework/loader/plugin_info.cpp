#include "loader/plugin_info.hpp"

#include <cstdlib>
#include <system_error>

#include "common/text.hpp"
#include "schema/embedded_schemas.hpp"
#include "schema/json_schema.hpp"

namespace rsoi::framework {

namespace fs = std::filesystem;
using nlohmann::json;

const PortInfo* PluginInfo::FindPort(std::string_view port) const {
  for (const auto& p : ports) {
    if (p.name == port) return &p;
  }
  return nullptr;
}

std::vector<std::string> PluginInfo::PortNames(std::optional<PortDirection> direction) const {
  std::vector<std::string> names;
  for (const auto& p : ports) {
    if (!direction || p.direction == *direction) names.push_back(p.name);
  }
  return names;
}

namespace {
const SchemaValidator& PluginSchema() {
  static const SchemaValidator validator(json::parse(kPluginSchemaText));
  return validator;
}

}  // namespace

TriggerSpec ReadTrigger(const json& j) {
  TriggerSpec t;
  if (j.contains("rate_hz")) {
    t.kind = TriggerSpec::Kind::kPeriodic;
    t.rate_hz = j.at("rate_hz").get<double>();
  } else if (j.contains("on_input")) {
    t.kind = TriggerSpec::Kind::kOnInput;
    t.port = j.at("on_input").get<std::string>();
  }
  return t;
}

std::optional<PluginInfo> ReadPluginInfo(const fs::path& plugin_json, Diagnostics& out) {
  const std::string file = plugin_json.string();
  auto doc = ReadJsonFile(plugin_json, file, out);
  if (!doc) return std::nullopt;
  if (!PluginSchema().Validate(*doc, file, "", out)) return std::nullopt;

  PluginInfo info;
  info.name = doc->at("name").get<std::string>();
  info.version = doc->at("version").get<std::string>();
  info.kind = doc->at("kind").get<std::string>();
  info.description = doc->at("description").get<std::string>();
  info.manifest_path = fs::absolute(plugin_json).lexically_normal();
  info.library_path = (info.manifest_path.parent_path() / doc->at("library").get<std::string>()).lexically_normal();
  info.realtime = doc->value("realtime", false);
  info.config_schema = doc->value("config_schema", json::object());
  info.example_config = doc->value("example_config", json());
  if (doc->contains("trigger")) info.trigger = ReadTrigger(doc->at("trigger"));

  bool ok = true;
  const auto& ports = doc->at("ports");
  for (std::size_t i = 0; i < ports.size(); ++i) {
    const auto& p = ports[i];
    PortInfo port;
    port.name = p.at("name").get<std::string>();
    port.direction = p.at("direction").get<std::string>() == "input" ? PortDirection::kInput : PortDirection::kOutput;
    port.type = p.at("type").get<std::string>();
    port.units = p.value("units", "");
    port.doc = p.value("doc", "");
    port.required = port.direction == PortDirection::kInput && p.value("required", true);
    if (port.direction == PortDirection::kOutput && port.type == kAnyTypeName) {
      out.push_back(Error(file, "/ports/" + std::to_string(i) + "/type",
                          "an output must name a concrete type; \"*\" is for inputs only"));
      ok = false;
    }
    if (info.FindPort(port.name) != nullptr) {
      out.push_back(Error(file, "/ports/" + std::to_string(i) + "/name", "duplicate port name " + Quote(port.name)));
      ok = false;
    }
    info.ports.push_back(std::move(port));
  }
  if (info.trigger.kind == TriggerSpec::Kind::kOnInput) {
    const PortInfo* p = info.FindPort(info.trigger.port);
    if (p == nullptr || p->direction != PortDirection::kInput) {
      out.push_back(Error(file, "/trigger/on_input",
                          "no input called " + Quote(info.trigger.port) + "; expected one of " +
                              QuotedList(info.PortNames(PortDirection::kInput)) +
                              DidYouMean(info.trigger.port, info.PortNames(PortDirection::kInput))));
      ok = false;
    }
  }
  try {
    SchemaValidator check(info.config_schema);
    if (!info.example_config.is_null()) {
      json example = info.example_config;
      ApplyDefaults(info.config_schema, example);
      ok = check.Validate(example, file, "/example_config", out) && ok;
    }
  } catch (const std::invalid_argument& e) {
    out.push_back(Error(file, "/config_schema", e.what()));
    ok = false;
  }
  if (!ok) return std::nullopt;
  return info;
}

PluginRegistry PluginRegistry::Discover(const std::vector<fs::path>& directories) {
  PluginRegistry reg;
  for (const auto& dir : directories) {
    reg.searched_.push_back(dir);
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> found;
    for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (it->is_regular_file(ec) && it->path().filename() == "plugin.json") found.push_back(it->path());
    }
    std::sort(found.begin(), found.end());
    for (const auto& path : found) {
      Diagnostics diags;
      auto info = ReadPluginInfo(path, diags);
      if (!info) {
        for (auto& d : diags) d.severity = Diagnostic::Severity::kWarning;
        reg.problems_.insert(reg.problems_.end(), diags.begin(), diags.end());
        continue;
      }
      if (const PluginInfo* prior = reg.Find(info->name)) {
        reg.problems_.push_back(Warning(
            path.string(), "",
            "plugin " + Quote(info->name) + " is shadowed by " + prior->manifest_path.string() + ", found first"));
        continue;
      }
      reg.Add(std::move(*info));
    }
  }
  return reg;
}

void PluginRegistry::Add(PluginInfo info) {
  std::string name = info.name;
  plugins_.emplace(std::move(name), std::move(info));
}

const PluginInfo* PluginRegistry::Find(std::string_view name) const {
  auto it = plugins_.find(std::string(name));
  return it == plugins_.end() ? nullptr : &it->second;
}

std::vector<std::string> PluginRegistry::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, info] : plugins_) names.push_back(name);
  return names;
}

fs::path ExecutableDirectory() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : self.parent_path();
}

namespace {
void AppendColonSeparated(const char* env, std::vector<std::string>& out) {
  if (env == nullptr) return;
  std::string_view rest(env);
  while (!rest.empty()) {
    const auto colon = rest.find(':');
    if (colon != 0) out.emplace_back(rest.substr(0, colon));
    if (colon == std::string_view::npos) break;
    rest.remove_prefix(colon + 1);
  }
}
}  // namespace

std::vector<std::string> DataSearchPath(const fs::path& first) {
  std::vector<std::string> dirs;
  if (!first.empty()) dirs.push_back(first.string());
  std::error_code ec;
  dirs.push_back(fs::current_path(ec).string());
  AppendColonSeparated(std::getenv("RSOI_DATA_PATH"), dirs);
  dirs.push_back((ExecutableDirectory() / ".." / "share" / "rsoi").lexically_normal().string());
  return dirs;
}

std::vector<fs::path> ManifestSearchPath() {
  std::vector<std::string> roots;
  AppendColonSeparated(std::getenv("RSOI_DATA_PATH"), roots);
  std::vector<fs::path> dirs{"manifests"};
  for (const auto& r : roots) dirs.push_back(fs::path(r) / "manifests");
  dirs.push_back((ExecutableDirectory() / ".." / "share" / "rsoi" / "manifests").lexically_normal());
  return dirs;
}

std::vector<fs::path> PluginSearchPath(const std::vector<fs::path>& extra) {
  std::vector<fs::path> dirs = extra;
  std::vector<std::string> env;
  AppendColonSeparated(std::getenv("RSOI_PLUGIN_PATH"), env);
  dirs.insert(dirs.end(), env.begin(), env.end());
  // The build tree and the install tree share this layout (bin/ beside lib/rsoi/plugins/);
  // an install with a multiarch libdir puts the plugins under that instead.
  const fs::path exe = ExecutableDirectory();
  dirs.push_back((exe / ".." / "lib" / "rsoi" / "plugins").lexically_normal());
  const fs::path libdir = (exe / ".." / RSOI_INSTALL_LIBDIR / "rsoi" / "plugins").lexically_normal();
  if (libdir != dirs.back()) dirs.push_back(libdir);
  return dirs;
}

}  // namespace rsoi::framework
