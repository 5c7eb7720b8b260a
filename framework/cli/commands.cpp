#include "cli/commands.hpp"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "common/text.hpp"
#include "exec/deployment.hpp"
#include "graph/graph.hpp"
#include "loader/library.hpp"
#include "manifest/manifest.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/text.hpp"
#include "rsoi/testing/conformance.hpp"

namespace rsoi::framework::cli {

namespace testing = rsoi::testing;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

void Print(const Diagnostics& d, std::ostream& err) {
  for (const auto& x : d) err << x.ToString() << "\n";
}

json ToJson(const Diagnostics& d) {
  json a = json::array();
  for (const auto& x : d) a.push_back(x.ToJson());
  return a;
}

json PortsJson(const std::vector<PortInfo>& ports) {
  json a = json::array();
  for (const auto& p : ports) {
    json pj = {
        {"name", p.name}, {"direction", ToString(p.direction)}, {"type", p.type}, {"units", p.units}, {"doc", p.doc}};
    if (p.direction == PortDirection::kInput) pj["required"] = p.required;
    a.push_back(pj);
  }
  return a;
}

std::string TriggerText(const TriggerSpec& t) {
  switch (t.kind) {
    case TriggerSpec::Kind::kPeriodic:
      return fmt::format("{} Hz", t.rate_hz);
    case TriggerSpec::Kind::kOnInput:
      return "on input " + t.port;
    case TriggerSpec::Kind::kNone:
      break;
  }
  return "none (set in the manifest)";
}

std::vector<fs::path> SearchPath(const CommonOptions& common) {
  return common.default_plugin_path ? PluginSearchPath(common.plugin_path) : common.plugin_path;
}

Deployment* g_running = nullptr;
extern "C" void OnSignal(int signal_number) {
  if (g_running != nullptr) g_running->RequestStop(signal_number);
}

}  // namespace

std::optional<std::string> ResolveManifest(const std::string& arg, const std::vector<fs::path>& dirs,
                                           std::ostream& err) {
  std::error_code ec;
  if (fs::is_regular_file(arg, ec) || arg.find('/') != std::string::npos) return arg;
  const std::string name = fs::path(arg).extension() == ".json" ? fs::path(arg).stem().string() : arg;
  std::vector<std::string> names;
  std::vector<std::string> searched_dirs;
  for (const auto& dir : dirs) {
    const fs::path candidate = dir / (name + ".json");
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
    searched_dirs.push_back(dir.string());
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() == ".json" && it->is_regular_file(ec)) names.push_back(it->path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  err << arg << ": no such file, and no manifest of that name" << DidYouMean(name, names) << "; "
      << (names.empty() ? std::string("none found") : "manifests by name: " + QuotedList(names, 50)) << " (searched "
      << fmt::format("{}", fmt::join(searched_dirs, ", ")) << ")\n";
  return std::nullopt;
}

std::optional<std::string> ResolveManifest(const std::string& arg, std::ostream& err) {
  return ResolveManifest(arg, ManifestSearchPath(), err);
}

int Validate(const std::vector<std::string>& manifests, const CommonOptions& common, std::ostream& out,
             std::ostream& err) {
  json results = json::array();
  bool all_ok = true;
  for (const auto& arg : manifests) {
    const auto resolved = ResolveManifest(arg, err);
    if (!resolved) {
      all_ok = false;
      if (common.json) results.push_back({{"manifest", arg}, {"valid", false}, {"errors", json::array()}});
      continue;
    }
    const std::string& file = *resolved;
    Diagnostics d;
    ValidationOptions opts;
    opts.plugin_path = common.plugin_path;
    opts.search_default_paths = common.default_plugin_path;
    auto v = ValidateManifest(file, opts, d);
    all_ok = all_ok && v.has_value();
    if (common.json) {
      results.push_back({{"manifest", file}, {"valid", v.has_value()}, {"errors", ToJson(d)}});
    } else if (v) {
      out << file << ": valid (" << v->manifest.instances.size() << " instances, " << v->manifest.connections.size()
          << " connections)\n";
    } else {
      Print(d, err);
    }
  }
  if (common.json) out << results.dump(2) << "\n";
  return all_ok ? 0 : 1;
}

int Run(const RunArgs& args, const CommonOptions& common, std::ostream& out, std::ostream& err) {
  Diagnostics d;
  ValidationOptions opts;
  opts.plugin_path = common.plugin_path;
  opts.search_default_paths = common.default_plugin_path;
  opts.mode = args.mode;
  opts.duration_s = args.duration_s;
  const auto manifest = ResolveManifest(args.manifest, err);
  if (!manifest) return static_cast<int>(ExitCode::kSetup);
  if (args.replay) {
    std::error_code ec;
    const std::string file = std::filesystem::absolute(*args.replay, ec).string();
    opts.config_overrides["mcap_player"] = {{"file", file}};
  }
  auto v = ValidateManifest(*manifest, opts, d);
  if (v && args.replay &&
      std::none_of(v->manifest.instances.begin(), v->manifest.instances.end(),
                   [](const InstanceDecl& i) { return i.plugin == "mcap_player"; })) {
    err << *manifest << ": no mcap_player instance to play " << *args.replay
        << " (rsoi replay sets the file of each mcap_player instance; add one whose topics feed the instances to "
           "re-run)\n";
    return static_cast<int>(ExitCode::kSetup);
  }
  if (!v) {
    Print(d, err);
    return static_cast<int>(ExitCode::kSetup);
  }
  std::unique_ptr<Deployment> dep;
  try {
    RunOptions ro;
    ro.output_dir = args.out_dir;
    ro.duration_s = args.duration_s;
    ro.progress = !args.quiet;
    ro.progress_line = args.progress_line;
    ro.process = args.process.value_or("");
    ro.domain_id = args.domain_id;
    ro.partition = args.partition;
    ro.wait_peers_s = args.wait_peers_s;
    ro.security_dir = args.security;
    if (args.record || args.record_compression || args.record_chunk_kib || args.record_critical) {
      RecordOptions rec;  // on top of the manifest's record section, if any
      rec.path = args.record.value_or("");
      if (args.record_compression) {
        rec.compression = mcap::ParseCompression(*args.record_compression);
        rec.compression_set = true;
      }
      if (args.record_chunk_kib) {
        rec.chunk_size = *args.record_chunk_kib * 1024;
        rec.chunk_size_set = true;
      }
      rec.critical = args.record_critical;
      ro.record = rec;
    }
    if (args.serve || args.serve_token || args.serve_rate_hz) {
      try {
        ro.serve = ParseServeAddress(args.serve.value_or(""));
      } catch (const std::invalid_argument& e) {
        err << e.what() << "\n";
        return static_cast<int>(ExitCode::kUsage);
      }
      ro.serve->token = args.serve_token.value_or("");
      if (args.serve_rate_hz) ro.serve->scalar_rate_hz = *args.serve_rate_hz;
    }
    dep = Deployment::Create(std::move(*v), ro);
  } catch (const SetupError& e) {
    Print(e.diagnostics(), err);
    return static_cast<int>(ExitCode::kSetup);
  }
  g_running = dep.get();
  auto old_int = std::signal(SIGINT, OnSignal);
  auto old_term = std::signal(SIGTERM, OnSignal);
  const ExitCode code = dep->Run();
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  g_running = nullptr;
  if (common.json) {
    out << dep->Summary().dump(2) << "\n";
  } else if (!args.quiet) {
    out << dep->SummaryText();
    out << "summary written to " << dep->output_dir() << "/summary.json\n";
  }
  return static_cast<int>(code);
}

int BagInfo(const std::string& file, const CommonOptions& common, std::ostream& out, std::ostream& err) {
  mcap::FileInfo info;
  try {
    info = mcap::ReadInfo(file);
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kSetup);
  }
  std::vector<std::string> compressions;
  for (const auto& c : info.compressions) compressions.push_back(c.empty() ? "none" : c);
  const std::string compression = fmt::format("{}", fmt::join(compressions, ", "));
  const double duration_s = info.message_count > 0 ? static_cast<double>(info.end_time - info.start_time) * 1e-9 : 0.0;
  if (common.json) {
    nlohmann::ordered_json j{{"file", file},
                             {"size_bytes", info.file_size},
                             {"profile", info.profile},
                             {"library", info.library},
                             {"indexed", info.summary},
                             {"truncated", info.truncated},
                             {"messages", info.message_count},
                             {"chunks", info.chunk_count},
                             {"compression", compression},
                             {"start_ns", info.start_time},
                             {"end_ns", info.end_time},
                             {"duration_s", duration_s}};
    if (info.truncated) j["truncation"] = info.truncation_note;
    nlohmann::ordered_json channels = nlohmann::ordered_json::array();
    for (const auto& c : info.channels) {
      channels.push_back({{"topic", c.topic},
                          {"type", c.schema_name},
                          {"serialization", c.message_encoding},
                          {"count", c.message_count},
                          {"rsoi_type", c.metadata.count("rsoi_type") ? c.metadata.at("rsoi_type") : ""}});
    }
    j["topics"] = channels;
    nlohmann::ordered_json meta = nlohmann::ordered_json::array();
    for (const auto& [name, m] : info.metadata) meta.push_back(name);
    j["metadata"] = meta;
    out << j.dump(2) << "\n";
    return 0;
  }
  out << fmt::format("Files:             {}\n", file);
  out << fmt::format("Bag size:          {:.1f} MiB\n", static_cast<double>(info.file_size) / (1024.0 * 1024.0));
  out << fmt::format("Storage id:        mcap (profile {}, written by {})\n", info.profile, info.library);
  out << fmt::format("Duration:          {:.9f}s\n", duration_s);
  out << fmt::format("Start:             {:.9f}s\n", static_cast<double>(info.start_time) * 1e-9);
  out << fmt::format("End:               {:.9f}s\n", static_cast<double>(info.end_time) * 1e-9);
  out << fmt::format("Messages:          {}\n", info.message_count);
  out << fmt::format("Chunks:            {} ({})\n", info.chunk_count, compression.empty() ? "none" : compression);
  if (info.truncated) out << "Truncated:         yes: " << info.truncation_note << "\n";
  std::size_t width = 0;
  for (const auto& c : info.channels) width = std::max(width, c.topic.size());
  const char* label = "Topic information: ";
  for (const auto& c : info.channels) {
    out << fmt::format("{}Topic: {:<{}} | Type: {} | Count: {} | Serialization Format: {}\n", label, c.topic, width,
                       c.schema_name, c.message_count, c.message_encoding);
    label = "                   ";
  }
  std::vector<std::string> names;
  for (const auto& [name, m] : info.metadata) names.push_back(name);
  const std::string meta = fmt::format("{}", fmt::join(names, ", "));
  if (!meta.empty()) out << "Metadata:          " << meta << "\n";
  return 0;
}

int BagEcho(const std::string& file, const std::string& topic, std::uint64_t limit, std::ostream& out,
            std::ostream& err) {
  try {
    mcap::MessageReader reader(file);
    const mcap::ChannelInfo* channel = nullptr;
    std::vector<std::string> topics;
    for (const auto& c : reader.info().channels) {
      topics.push_back(c.topic);
      if (c.topic == topic) channel = &c;
    }
    if (channel == nullptr) {
      err << "error: " << file << " has no topic " << Quote(topic) << DidYouMean(topic, topics)
          << "; its topics: " << QuotedList(topics) << "\n";
      return static_cast<int>(ExitCode::kUsage);
    }
    const bool json_channel = channel->message_encoding == "json";
    const ros2::Mapping* mapping = json_channel ? nullptr : ros2::FindMappingByRosType(channel->schema_name);
    const TypeOps* type =
        mapping ? msg::StandardTypeOps(FullTypeName(mapping->rsoi_type, mapping->rsoi_version)) : nullptr;
    if (!json_channel && (channel->message_encoding != "cdr" || type == nullptr)) {
      err << "error: " << topic << " holds " << channel->schema_name << " (" << channel->message_encoding
          << "), which has no RSOI mapping to print it with\n";
      return static_cast<int>(ExitCode::kSetup);
    }
    std::unique_ptr<void, void (*)(void*)> value(
        type ? type->create() : nullptr, type ? type->destroy : [](void*) {});
    mcap::Message m;
    std::string line;
    for (std::uint64_t n = 0; (limit == 0 || n < limit) && reader.Next(m);) {
      if (m.channel_id != channel->id) continue;
      line = fmt::format(R"({{"log_time_ns":{},"sequence":{},"value":)", m.log_time, m.sequence);
      if (json_channel) {
        line.append(m.data.begin(), m.data.end());
      } else {
        ros2::CdrReader cdr(m.data.data(), m.data.size());
        mapping->decode(cdr, 0, 0, value.get());
        mapping->header(value.get()).seq = m.sequence;
        msg::AppendJson(*type, value.get(), line);
      }
      out << line << "}\n";
      ++n;
    }
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kSetup);
  }
  return 0;
}

int Plugins(const CommonOptions& common, std::ostream& out, std::ostream& err) {
  const auto reg = PluginRegistry::Discover(SearchPath(common));
  if (common.json) {
    json a = json::array();
    for (const auto& [name, p] : reg.plugins()) {
      a.push_back({{"name", p.name},
                   {"version", p.version},
                   {"kind", p.kind},
                   {"description", p.description},
                   {"plugin_json", p.manifest_path.string()},
                   {"ports", PortsJson(p.ports)}});
    }
    json searched = json::array();
    for (const auto& s : reg.searched()) searched.push_back(s.string());
    out << json{{"plugins", a}, {"searched", searched}, {"problems", ToJson(reg.problems())}}.dump(2) << "\n";
    return 0;
  }
  for (const auto& [name, p] : reg.plugins()) {
    out << fmt::format("{} {} ({}) — {}\n", p.name, p.version, p.kind, p.description);
    for (const auto& port : p.ports) {
      out << fmt::format("    {:<6} {:<18} {:<26} {}\n", port.direction == PortDirection::kInput ? "in" : "out",
                         port.name, port.type, port.units);
    }
  }
  if (reg.plugins().empty()) {
    out << "no plugins found; searched:";
    for (const auto& s : reg.searched()) out << " " << s.string();
    out << "\n";
  }
  Print(reg.problems(), err);
  return 0;
}

int Inspect(const std::string& plugin, bool load, const CommonOptions& common, std::ostream& out, std::ostream& err) {
  const auto reg = PluginRegistry::Discover(SearchPath(common));
  const PluginInfo* p = reg.Find(plugin);
  if (p == nullptr) {
    err << "rsoi inspect: unknown plugin " << Quote(plugin) << DidYouMean(plugin, reg.Names())
        << "; installed plugins: " << QuotedList(reg.Names()) << "\n";
    return 1;
  }
  std::string load_status = "not loaded";
  bool load_ok = true;
  if (load) {
    try {
      auto lib = PluginLibrary::Load(*p);
      load_status = fmt::format("loads; ABI version {}; compiled-in ports match plugin.json", lib->abi_version());
    } catch (const LoadError& e) {
      load_status = e.what();
      load_ok = false;
    }
  }
  if (common.json) {
    out << json{{"name", p->name},
                {"version", p->version},
                {"kind", p->kind},
                {"description", p->description},
                {"plugin_json", p->manifest_path.string()},
                {"library", p->library_path.string()},
                {"realtime", p->realtime},
                {"trigger", TriggerText(p->trigger)},
                {"ports", PortsJson(p->ports)},
                {"config_schema", p->config_schema},
                {"example_config", p->example_config},
                {"load", load_status},
                {"load_ok", load_ok}}
               .dump(2)
        << "\n";
    return load_ok ? 0 : 1;
  }
  out << fmt::format("{} {} ({})\n  {}\n  plugin.json: {}\n  library:     {}\n  trigger:     {}\n  realtime:    {}\n",
                     p->name, p->version, p->kind, p->description, p->manifest_path.string(), p->library_path.string(),
                     TriggerText(p->trigger), p->realtime ? "yes" : "no");
  out << "  ports:\n";
  for (const auto& port : p->ports) {
    out << fmt::format("    {:<6} {:<18} {:<26} {:<8} {}{}\n", ToString(port.direction), port.name, port.type,
                       port.units, port.doc,
                       port.direction == PortDirection::kInput && !port.required ? " (optional)" : "");
  }
  if (p->config_schema.contains("properties")) {
    out << "  config:\n";
    for (const auto& [key, s] : p->config_schema["properties"].items()) {
      out << fmt::format("    {:<18} {:<10} {}{}\n", key, s.value("type", json("")).dump(), s.value("description", ""),
                         s.contains("default") ? " [default " + s["default"].dump() + "]" : "");
    }
  }
  out << "  load: " << load_status << "\n";
  return load_ok ? 0 : 1;
}

int Conformance(const std::vector<std::string>& plugins, int steps, const CommonOptions& common, std::ostream& out,
                std::ostream& err) {
  testing::ConformanceOptions opts;
  opts.steps = steps;
  opts.plugin_path = common.plugin_path;
  opts.search_default_paths = common.default_plugin_path;
  json reports = json::array();
  int failed = 0;
  for (const auto& p : plugins) {
    const auto report = testing::RunConformance(p, opts);
    failed += report.passed() ? 0 : 1;
    if (common.json) {
      reports.push_back(json::parse(report.ToJson()));
    } else {
      out << report.ToText();
    }
  }
  if (common.json) {
    out << json{{"passed", failed == 0}, {"plugins", reports}}.dump(2) << "\n";
  } else {
    out << "conformance: " << plugins.size() - static_cast<std::size_t>(failed) << " of " << plugins.size()
        << " plugin(s) conform\n";
  }
  (void)err;
  return failed == 0 ? 0 : 1;
}

int Graph(const std::string& manifest, const std::string& svg_path, const CommonOptions& common, std::ostream& out,
          std::ostream& err) {
  Diagnostics d;
  ValidationOptions opts;
  opts.plugin_path = common.plugin_path;
  opts.search_default_paths = common.default_plugin_path;
  opts.duration_s = 1.0;  // a graph needs no duration
  const auto file = ResolveManifest(manifest, err);
  if (!file) return 1;
  auto v = ValidateManifest(*file, opts, d);
  if (!v) {
    Print(d, err);
    return 1;
  }
  const std::string dot = ToDot(*v);
  if (svg_path.empty()) {
    out << dot;
    return 0;
  }
  const std::string dot_path = svg_path + ".dot";
  std::ofstream(dot_path) << dot;
  const std::string cmd = "dot -Tsvg '" + dot_path + "' -o '" + svg_path + "'";
  if (std::system(cmd.c_str()) != 0) {
    err << "rsoi graph: Graphviz `dot` failed or is not installed; the DOT text is in " << dot_path << "\n";
    return 1;
  }
  fs::remove(dot_path);
  out << "wrote " << svg_path << "\n";
  return 0;
}

}  // namespace rsoi::framework::cli
