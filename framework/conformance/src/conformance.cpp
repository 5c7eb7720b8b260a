#include "rsoi/testing/conformance.hpp"

#include <dlfcn.h>

#include <memory>

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "common/text.hpp"
#include "loader/library.hpp"
#include "loader/plugin_info.hpp"
#include "rig.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/text.hpp"
#include "samples.hpp"
#include "schema/json_schema.hpp"

namespace rsoi::testing {

namespace fs = std::filesystem;
using framework::PluginInfo;
using framework::PluginLibrary;
using nlohmann::json;
using Outcome = ConformanceCheck::Outcome;

bool ConformanceReport::passed() const {
  if (checks.empty()) return false;
  for (const auto& c : checks) {
    if (c.outcome == Outcome::kFail) return false;
  }
  return true;
}

const ConformanceCheck* ConformanceReport::Find(std::string_view check) const {
  for (const auto& c : checks) {
    if (c.name == check) return &c;
  }
  return nullptr;
}

std::string ConformanceReport::ToText() const {
  std::string out = (plugin.empty() ? target : plugin) + (plugin_json.empty() ? "" : " (" + plugin_json + ")") + ": " +
                    (passed() ? "conforms" : "DOES NOT CONFORM") + "\n";
  for (const auto& c : checks) {
    const char* tag = c.outcome == Outcome::kPass ? "pass" : c.outcome == Outcome::kFail ? "FAIL" : "skip";
    out += "  " + std::string(tag) + "  " + c.name + ": " + c.message + "\n";
  }
  return out;
}

std::string ConformanceReport::ToJson() const {
  json checks_json = json::array();
  for (const auto& c : checks) {
    checks_json.push_back({{"name", c.name},
                           {"outcome", c.outcome == Outcome::kPass   ? "pass"
                                       : c.outcome == Outcome::kFail ? "fail"
                                                                     : "skip"},
                           {"message", c.message}});
  }
  return json{{"target", target},   {"plugin", plugin},   {"plugin_json", plugin_json},
              {"library", library}, {"passed", passed()}, {"checks", checks_json}}
      .dump(2);
}

namespace {

struct Context {
  ConformanceReport& report;
  const ConformanceOptions& options;
  std::optional<PluginInfo> info;
  std::shared_ptr<PluginLibrary> library;
  std::string example;  // example config, defaults applied, as JSON text

  void Add(std::string_view name, Outcome outcome, std::string message) {
    report.checks.push_back({std::string(name), outcome, std::move(message)});
  }
  void Skip(std::string_view name, const std::string& why) { Add(name, Outcome::kSkip, why); }
};

std::string Join(const framework::Diagnostics& d) {
  std::vector<std::string> all;
  for (const auto& x : d) all.push_back(x.ToString());
  return fmt::format("{}", fmt::join(all, "; "));
}

/// Finds plugin.json (and so the library) from a name, a plugin.json or a library path.
fs::path Resolve(Context& ctx, std::string& problem) {
  const std::string& target = ctx.report.target;
  fs::path p(target);
  if (p.extension() == ".json") return p;
  if (p.extension() == ".so" || fs::is_regular_file(p)) return p.parent_path() / "plugin.json";
  const auto dirs =
      ctx.options.search_default_paths ? framework::PluginSearchPath(ctx.options.plugin_path) : ctx.options.plugin_path;
  const auto registry = framework::PluginRegistry::Discover(dirs);
  if (const PluginInfo* found = registry.Find(target)) return found->manifest_path;
  std::vector<std::string> shown;
  shown.reserve(dirs.size());
  for (const auto& d : dirs) shown.push_back(d.string());
  const std::string searched = fmt::format("{}", fmt::join(shown, ", "));
  problem = "no plugin named " + framework::Quote(target) + framework::DidYouMean(target, registry.Names()) +
            " under " + searched;
  return {};
}

void CheckLoadsAndPluginJson(Context& ctx) {
  std::string problem;
  const fs::path plugin_json = Resolve(ctx, problem);
  if (plugin_json.empty()) {
    ctx.Add(kCheckLoads, Outcome::kFail, problem);
    return;
  }
  ctx.report.plugin_json = plugin_json.string();
  framework::Diagnostics diags;
  ctx.info = framework::ReadPluginInfo(plugin_json, diags);
  const fs::path so = fs::path(ctx.report.target).extension() == ".so" ? fs::path(ctx.report.target)
                      : ctx.info                                       ? ctx.info->library_path
                                                                       : fs::path();
  ctx.report.library = so.string();
  if (so.empty()) {
    ctx.Add(kCheckLoads, Outcome::kFail, "cannot find the library: " + plugin_json.string() + " is unreadable");
  } else {
    try {
      ctx.library = PluginLibrary::LoadFile(so);
      ctx.Add(kCheckLoads, Outcome::kPass,
              so.string() + " loads; ABI version " + std::to_string(ctx.library->abi_version()) + "; registers " +
                  framework::Quote(ctx.library->name()) + " " + ctx.library->version());
    } catch (const framework::LoadError& e) {
      ctx.Add(kCheckLoads, Outcome::kFail, e.what());
    }
  }
  if (!ctx.info) {
    ctx.Add(kCheckPluginJson, Outcome::kFail, Join(diags));
    return;
  }
  ctx.report.plugin = ctx.info->name;
  if (!ctx.library) {
    ctx.Skip(kCheckPluginJson, "the library did not load");
    return;
  }
  if (ctx.library->name() != ctx.info->name) {
    ctx.Add(kCheckPluginJson, Outcome::kFail,
            "the library registers " + framework::Quote(ctx.library->name()) + " but plugin.json names " +
                framework::Quote(ctx.info->name));
    ctx.library.reset();
    return;
  }
  try {
    const auto diffs = framework::ComparePorts(ctx.library->CompiledPorts(), ctx.info->ports);
    if (!diffs.empty()) {
      ctx.Add(kCheckPluginJson, Outcome::kFail,
              "compiled-in ports differ from plugin.json: " + fmt::format("{}", fmt::join(diffs, "; ")));
      ctx.library.reset();
      return;
    }
  } catch (const framework::LoadError& e) {
    ctx.Add(kCheckPluginJson, Outcome::kFail, e.what());
    ctx.library.reset();
    return;
  }
  ctx.Add(kCheckPluginJson, Outcome::kPass,
          "valid; its " + std::to_string(ctx.info->ports.size()) + " port(s) match the compiled-in ones");
}

/// A config the schema must refuse: the first typed property given a value of another type, or
/// an unknown key.
std::optional<std::pair<json, std::string>> BrokenConfig(const json& schema, const json& example) {
  if (auto props = schema.find("properties"); props != schema.end()) {
    for (const auto& [key, sub] : props->items()) {
      if (!sub.contains("type") || !sub["type"].is_string()) continue;
      const std::string type = sub["type"];
      json bad = example;
      const bool vowel = type == "integer" || type == "array" || type == "object";
      bad[key] = type == "string" ? json(12345) : json(std::string(vowel ? "not an " : "not a ") + type);
      return std::make_pair(bad, "/" + key + " = " + bad[key].dump());
    }
  }
  if (schema.value("additionalProperties", json(true)) == json(false)) {
    json bad = example;
    bad["no_such_key"] = 1;
    return std::make_pair(bad, "an unknown key \"no_such_key\"");
  }
  return std::nullopt;
}

void CheckConfigSchema(Context& ctx) {
  const PluginInfo& info = *ctx.info;
  json example = info.example_config.is_null() ? json::object() : info.example_config;
  framework::ApplyDefaults(info.config_schema, example);
  ctx.example = example.dump();
  try {
    framework::SchemaValidator validator(info.config_schema);
    framework::Diagnostics d;
    if (!validator.Validate(example, info.manifest_path.string(), "/example_config", d)) {
      ctx.Add(kCheckConfigSchema, Outcome::kFail,
              std::string(info.example_config.is_null() ? "plugin.json has no example_config and {} is refused: "
                                                        : "the example_config is refused: ") +
                  Join(d));
      return;
    }
    const auto broken = BrokenConfig(info.config_schema, example);
    if (!broken) {
      ctx.Add(kCheckConfigSchema, Outcome::kFail,
              "config_schema accepts anything: declare each key's \"type\" and \"additionalProperties\": false");
      return;
    }
    d.clear();
    if (validator.Validate(broken->first, info.manifest_path.string(), "/config", d)) {
      ctx.Add(kCheckConfigSchema, Outcome::kFail,
              "config_schema accepts a broken config (" + broken->second + "); declare the key's type");
      return;
    }
    // The plugin itself, handed the broken config, must fail with an error, not crash.
    detail::Rig rig(info, ctx.library, 1, true);
    const auto level = spdlog::get_level();
    spdlog::set_level(spdlog::level::off);  // the failure below is the expected outcome
    const bool configured =
        rig.instance(0).Configure(Config::Parse(broken->first.dump(), "<broken config>", "/config"));
    spdlog::set_level(level);
    ctx.Add(kCheckConfigSchema, Outcome::kPass,
            "example accepted; broken config (" + broken->second + ") refused: " + d.front().message +
                (configured ? "" : "; OnConfigure refused it too: " + rig.instance(0).stats().last_error));
  } catch (const std::invalid_argument& e) {
    ctx.Add(kCheckConfigSchema, Outcome::kFail, std::string("config_schema is not a usable JSON Schema: ") + e.what());
  }
}

void CheckLifecycle(Context& ctx) {
  detail::Rig rig(*ctx.info, ctx.library, 1, true);
  framework::Instance& dut = rig.instance(0);
  const int n = ctx.options.steps;
  std::string failure;
  auto phase = [&](const char* what, bool ok) {
    if (!ok && failure.empty()) {
      failure = std::string(what) + " failed (state " + std::string(ToString(dut.state())) + ")" +
                (dut.stats().last_error.empty() ? "" : ": " + dut.stats().last_error);
    }
    return ok;
  };
  for (int round = 0; round < 2 && failure.empty(); ++round) {
    const char* which = round == 0 ? "" : "re-";
    if (!phase(round == 0 ? "configure" : "reconfigure",
               dut.Configure(Config::Parse(ctx.example, ctx.info->manifest_path.string(), "/example_config")))) {
      break;
    }
    if (!phase(round == 0 ? "activate" : "re-activate", dut.Activate(rig.now()))) break;
    for (int i = 0; i < n && dut.state() == LifecycleState::kActive; ++i) rig.Step(true);
    if (!phase((std::string("stepping ") + std::to_string(n) + " times after " + which + "activation").c_str(),
               dut.state() == LifecycleState::kActive &&
                   dut.stats().steps == static_cast<std::uint64_t>(round + 1) * static_cast<std::uint64_t>(n))) {
      break;
    }
    if (!phase("deactivate", dut.Deactivate(rig.now()))) break;
    if (!phase("cleanup", dut.Cleanup())) break;
  }
  std::string fed = rig.unfed().empty() ? "" : "; inputs left unconnected (type not generated): ";
  for (const auto& u : rig.unfed()) fed += u + " ";
  if (failure.empty()) {
    ctx.Add(kCheckLifecycle, Outcome::kPass,
            "configure, activate, " + std::to_string(n) + " steps, deactivate, cleanup, twice" + fed);
  } else {
    ctx.Add(kCheckLifecycle, Outcome::kFail, failure);
  }
  if (dut.stats().errors == 0) {
    ctx.Add(kCheckNoEscape, Outcome::kPass, "no hook threw or returned kError");
  } else {
    ctx.Add(kCheckNoEscape, Outcome::kFail,
            "after " + std::to_string(dut.stats().steps) + " step(s): " + dut.stats().last_error +
                " (the runtime contained it)");
  }
}

/// First non-finite output sample, as "port \"x\" sample N: Type.field[i] is NaN", or "".
std::string NonFinite(detail::Rig& rig) {
  for (auto& tap : rig.taps(0)) {
    void* v = tap.type->create();
    rsoi::detail::SampleInfo info;
    std::uint64_t k = 0;
    std::string found;
    while (tap.channel->Pop(v, &info)) {
      ++k;
      if (!found.empty()) continue;
      const std::string field = msg::FirstNonFinite(*tap.type, v);
      if (!field.empty()) found = "port \"" + tap.port + "\" sample " + std::to_string(k) + ": " + field;
    }
    tap.type->destroy(v);
    if (!found.empty()) return found;
  }
  return "";
}

/// For robots: the last Pose written on each Pose output, while stale, must not move.
std::string RobotMoved(detail::Rig& rig, std::size_t grace) {
  for (auto& tap : rig.taps(0)) {
    if (std::string_view(tap.type->name) != "rsoi.msg.Pose") continue;
    msg::Pose first;
    msg::Pose v;
    rsoi::detail::SampleInfo info;
    std::size_t k = 0;
    while (tap.channel->Pop(&v, &info)) {
      if (++k == grace) first = v;
      if (k > grace && (v.position - first.position).norm() > 1e-9) {
        return "robot output \"" + tap.port + "\" moved by " + std::to_string((v.position - first.position).norm()) +
               " m while its inputs were stale";
      }
    }
  }
  return "";
}

/// For robots: with no input ever received, no Pose output may move.
std::string RobotMovedWithoutInput(detail::Rig& rig) {
  for (int i = 0; i < 20; ++i) rig.Step(false);
  return RobotMoved(rig, 1);
}

void CheckStaleInputs(Context& ctx) {
  std::string problem;
  {
    // Fed for 20 ticks, then nothing: the inputs go stale after max_age (5 periods).
    detail::Rig rig(*ctx.info, ctx.library, 1, true);
    if (!rig.Start(ctx.example, ctx.info->manifest_path.string())) {
      ctx.Skip(kCheckStaleInputs, "the plugin did not start: " + rig.instance(0).stats().last_error);
      return;
    }
    for (int i = 0; i < 20; ++i) rig.Step(true);
    for (int i = 0; i < 60; ++i) rig.Step(false);
    if (rig.instance(0).stats().errors > 0) problem = "with stale inputs: " + rig.instance(0).stats().last_error;
    if (problem.empty()) {
      const std::string nan = NonFinite(rig);  // drains every output
      if (!nan.empty()) problem = "a NaN or infinite value on " + nan + " (fed 20 samples, then none)";
    }
    if (problem.empty() && ctx.info->kind == "robot") {
      for (int i = 0; i < 40; ++i) rig.Step(false);
      problem = RobotMoved(rig, 2);
    }
  }
  if (problem.empty()) {
    // Connected (as validation guarantees for required inputs) but never written: kNoData.
    detail::Rig rig(*ctx.info, ctx.library, 1, true);
    if (rig.Start(ctx.example, ctx.info->manifest_path.string())) {
      for (int i = 0; i < 50; ++i) rig.Step(false);
      if (rig.instance(0).stats().errors > 0) problem = "with absent inputs: " + rig.instance(0).stats().last_error;
      if (problem.empty()) {
        const std::string nan = NonFinite(rig);
        if (!nan.empty()) problem = "a NaN or infinite value on " + nan + " before any input arrived";
      }
      if (problem.empty() && ctx.info->kind == "robot") problem = RobotMovedWithoutInput(rig);
    } else {
      problem = "it does not start: " + rig.instance(0).stats().last_error;
    }
  }
  if (problem.empty()) {
    ctx.Add(kCheckStaleInputs, Outcome::kPass,
            std::string("fresh, stale and absent inputs: no error, every output finite") +
                (ctx.info->kind == "robot" ? ", the robot holds still" : ""));
  } else {
    ctx.Add(kCheckStaleInputs, Outcome::kFail, problem);
  }
}

void CheckNoAllocation(Context& ctx) {
  if (!ctx.info->realtime) {
    ctx.Skip(kCheckNoAllocation, "plugin.json does not declare \"realtime\": true");
    return;
  }
  if (!detail::AllocationCountingWorks()) {
    ctx.Skip(kCheckNoAllocation,
             "allocations cannot be counted in this process (operator new is replaced elsewhere, e.g. by a "
             "sanitizer runtime)");
    return;
  }
  // Outputs go to one reused slot, as on a deployed connection in steady state: the allocation a
  // message's vectors make when copied into a never-used slot is the channel's, not the plugin's.
  detail::Rig rig(*ctx.info, ctx.library, 1, true, detail::Rig::Capture::kLatest);
  if (!rig.Start(ctx.example, ctx.info->manifest_path.string())) {
    ctx.Skip(kCheckNoAllocation, "the plugin did not start");
    return;
  }
  constexpr int kWarmUp = 3;
  for (int i = 0; i < kWarmUp; ++i) rig.Step(true);
  std::uint64_t allocations = 0;
  const int n = ctx.options.steps;
  for (int i = 0; i < n; ++i) allocations += rig.StepCountingAllocations(i < n / 2);
  if (allocations == 0) {
    ctx.Add(kCheckNoAllocation, Outcome::kPass,
            std::to_string(n) + " steps after " + std::to_string(kWarmUp) + " warm-up steps allocated nothing");
  } else {
    ctx.Add(kCheckNoAllocation, Outcome::kFail,
            "OnStep allocated " + std::to_string(allocations) + " time(s) in " + std::to_string(n) + " steps after " +
                std::to_string(kWarmUp) + " warm-up steps, but plugin.json declares \"realtime\": true");
  }
}

/// Every output sample of one port, as owned copies.
struct Recorded {
  std::string port;
  const TypeOps* type = nullptr;
  std::vector<std::unique_ptr<void, void (*)(void*) noexcept>> values;
};

/// Every output sample of instance `i`, per port (only types with a field list can be compared).
std::vector<Recorded> Record(detail::Rig& rig, int i) {
  std::vector<Recorded> out;
  for (auto& tap : rig.taps(i)) {
    Recorded r{tap.port, tap.type, {}};
    rsoi::detail::SampleInfo info;
    if (tap.type->description != nullptr) {
      for (;;) {
        std::unique_ptr<void, void (*)(void*) noexcept> v(tap.type->create(), tap.type->destroy);
        if (!tap.channel->Pop(v.get(), &info)) break;
        r.values.push_back(std::move(v));
      }
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::string AsText(const Recorded& r, std::size_t k) {
  std::string row;
  if (k >= r.values.size()) return "nothing";
  (void)msg::AppendCsvRow(*r.type, r.values[k].get(), row);
  return row;
}

void CheckInstances(Context& ctx) {
  const int n = ctx.options.steps / 2;
  auto run = [&](int count) {
    detail::Rig rig(*ctx.info, ctx.library, count, true);
    if (!rig.Start(ctx.example, ctx.info->manifest_path.string())) return std::vector<Recorded>{};
    for (int i = 0; i < n; ++i) rig.Step(true);
    return Record(rig, 0);
  };
  const auto alone = run(1);
  const auto beside = run(2);
  std::size_t compared = 0;
  for (std::size_t p = 0; p < alone.size() && p < beside.size(); ++p) {
    const Recorded& a = alone[p];
    const Recorded& b = beside[p];
    for (std::size_t k = 0; k < a.values.size(); ++k) {
      // Field by field (rsoi::msg::Equal), payloads by content: a cloud that differs only in its
      // points differs.
      if (k >= b.values.size() || !msg::Equal(*a.type, a.values[k].get(), b.values[k].get())) {
        ctx.Add(kCheckInstances, Outcome::kFail,
                "instance dut0 wrote other values when a second instance ran beside it (port \"" + a.port +
                    "\", sample " + std::to_string(k + 1) + ": \"" + AsText(a, k) + "\" alone, \"" + AsText(b, k) +
                    "\" beside another): the instances share state (a static or global variable?)");
        return;
      }
      ++compared;
    }
  }
  if (compared == 0) {
    ctx.Skip(kCheckInstances, "no output samples of a described type to compare");
  } else {
    ctx.Add(kCheckInstances, Outcome::kPass,
            std::to_string(compared) + " output samples identical with and without a second instance");
  }
}

void CheckUnloads(Context& ctx) {
  const std::string path = ctx.report.library;
  ctx.library.reset();
  if (framework::PluginLibrariesStayLoaded()) {
    ctx.Skip(kCheckUnloads, "RSOI_KEEP_PLUGINS_LOADED is set: libraries stay loaded for a leak checker");
    return;
  }
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (handle == nullptr) {
    ctx.Add(kCheckUnloads, Outcome::kPass, "unloaded once its last instance and handle were released");
    return;
  }
  ::dlclose(handle);
  ctx.Add(kCheckUnloads, Outcome::kFail,
          path +
              " stays loaded after its last instance and handle were released (a thread still running, a "
              "unique symbol, or a static it registered elsewhere keeps it mapped)");
}

}  // namespace

ConformanceReport RunConformance(const std::string& target, const ConformanceOptions& options) {
  ConformanceReport report;
  report.target = target;
  Context ctx{report, options, std::nullopt, nullptr, "{}"};
  CheckLoadsAndPluginJson(ctx);
  const bool usable = ctx.library && ctx.info;
  const char* why = "the plugin did not load or its plugin.json does not match it";
  for (auto check : {kCheckConfigSchema, kCheckLifecycle, kCheckStaleInputs, kCheckNoAllocation, kCheckInstances}) {
    if (!usable) {
      ctx.Skip(check, why);
      if (check == kCheckLifecycle) ctx.Skip(kCheckNoEscape, why);
      continue;
    }
    if (check == kCheckConfigSchema) CheckConfigSchema(ctx);
    if (check == kCheckLifecycle) CheckLifecycle(ctx);
    if (check == kCheckStaleInputs) CheckStaleInputs(ctx);
    if (check == kCheckNoAllocation) CheckNoAllocation(ctx);
    if (check == kCheckInstances) CheckInstances(ctx);
  }
  if (usable) {
    CheckUnloads(ctx);
  } else {
    ctx.Skip(kCheckUnloads, why);
  }
  return report;
}

}  // namespace rsoi::testing
