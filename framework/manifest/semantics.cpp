// Stage 2b (instance configs against their plugin's config_schema) and stage 3 (graph
// semantics) of manifest validation.
#include <map>
#include <set>

#include <fmt/ranges.h>

#include "common/text.hpp"
#include "graph/graph.hpp"
#include "manifest/manifest.hpp"
#include "schema/json_schema.hpp"

namespace rsoi::framework::detail {

namespace {

using nlohmann::json;

struct Checker {
  const Manifest& m;
  const PluginRegistry& registry;
  const ValidationOptions& options;
  Diagnostics& out;
  std::vector<const PluginInfo*> plugin_of;
  std::vector<bool> valid_connection;
  std::set<std::string> ambiguous;
  std::map<std::string, std::size_t> topic_owner;  ///< dds topic -> first connection naming it
  std::set<std::string> targeted;  ///< every "to" endpoint named by some connection  ///< ids declared twice or as
                                   ///< "runtime": their connections are not checked

  void Fail(const std::string& pointer, const std::string& message) { out.push_back(Error(m.file, pointer, message)); }

  /// The plugin of an endpoint's instance (the runtime's for "runtime"), or nullptr.
  const PluginInfo* PluginOf(std::string_view id) const {
    if (id == kRuntimeInstanceId) return &RuntimePluginInfo();
    const InstanceDecl* d = m.FindInstance(id);
    return d ? plugin_of[d->index] : nullptr;
  }

  std::string Describe(std::string_view id) const {
    const PluginInfo* p = PluginOf(id);
    return Quote(id) + (p ? " (" + p->name + ")" : "");
  }

  void Instances() {
    std::map<std::string, std::size_t> seen;
    plugin_of.assign(m.instances.size(), nullptr);
    for (const auto& inst : m.instances) {
      if (inst.id == kRuntimeInstanceId) {
        Fail(inst.Pointer() + "/id",
             "instance id \"runtime\" is reserved for the runtime's own ports; choose another id");
        ambiguous.insert(inst.id);
      } else if (auto it = seen.find(inst.id); it != seen.end()) {
        ambiguous.insert(inst.id);
        Fail(inst.Pointer() + "/id", "duplicate instance id " + Quote(inst.id) + " (first used at /instances/" +
                                         std::to_string(it->second) + "); instance ids must be unique");
      } else {
        seen.emplace(inst.id, inst.index);
      }
      const PluginInfo* info = registry.Find(inst.plugin);
      if (info == nullptr) {
        // The nearest name when there is one; the whole list (`rsoi plugins`) only otherwise.
        const std::string near = DidYouMean(inst.plugin, registry.Names());
        std::string msg = "unknown plugin " + Quote(inst.plugin) +
                          (near.empty() ? "; installed plugins: " + QuotedList(registry.Names()) : near);
        if (!registry.problems().empty()) {
          msg += " (" + std::to_string(registry.problems().size()) +
                 " plugin.json problem(s) found while searching; `rsoi plugins` lists them)";
        }
        Fail(inst.Pointer() + "/plugin", msg);
        continue;
      }
      plugin_of[inst.index] = info;
    }
  }

  void Configs(std::vector<InstanceDecl>& instances) {
    for (auto& inst : instances) {
      const PluginInfo* info = plugin_of[inst.index];
      if (info == nullptr) continue;
      ApplyDefaults(info->config_schema, inst.config);
      try {
        SchemaValidator validator(info->config_schema);
        Diagnostics found;
        validator.Validate(inst.config, m.file, inst.Pointer() + "/config", found);
        for (auto& d : found) {
          // No "config" written: point at the instance, where the key has to be added.
          if (!inst.config_given && d.pointer == inst.Pointer() + "/config") {
            d.pointer = inst.Pointer();
            d.message = "plugin " + Quote(info->name) + " needs a \"config\": " + d.message;
          }
          out.push_back(std::move(d));
        }
      } catch (const std::invalid_argument& e) {
        Fail(inst.Pointer() + "/plugin", "plugin " + Quote(info->name) + " has an unusable config_schema in " +
                                             info->manifest_path.string() + ": " + e.what());
      }
    }
  }

  std::vector<TriggerSpec> Triggers() {
    std::vector<TriggerSpec> triggers(m.instances.size());
    for (const auto& inst : m.instances) {
      const PluginInfo* info = plugin_of[inst.index];
      if (info == nullptr) continue;
      TriggerSpec t = inst.trigger.value_or(info->trigger);
      if (t.kind == TriggerSpec::Kind::kNone) {
        Fail(inst.Pointer(),
             "no trigger: plugin " + Quote(info->name) +
                 " has no default trigger; add \"trigger\": {\"rate_hz\": ...} or {\"on_input\": \"<input>\"}");
      } else if (t.kind == TriggerSpec::Kind::kOnInput) {
        const PortInfo* p = info->FindPort(t.port);
        const auto inputs = info->PortNames(PortDirection::kInput);
        if (p == nullptr) {
          Fail(inst.Pointer() + "/trigger/on_input", Describe(inst.id) + " has no input " + Quote(t.port) +
                                                         DidYouMean(t.port, inputs) +
                                                         "; its inputs: " + QuotedList(inputs));
        } else if (p->direction != PortDirection::kInput) {
          Fail(inst.Pointer() + "/trigger/on_input", Quote(t.port) + " is an output of " + Describe(inst.id) +
                                                         "; on_input needs one of its inputs: " + QuotedList(inputs));
        }
      }
      triggers[inst.index] = t;
    }
    return triggers;
  }

  /// Resolves one end of a connection; nullptr (with an error) when it does not name a port of
  /// the right direction.
  const PortInfo* End(const ConnectionDecl& c, const Endpoint& e, PortDirection want, const char* key) {
    const std::string pointer = c.Pointer() + "/" + key;
    if (e.instance != kRuntimeInstanceId && m.FindInstance(e.instance) == nullptr) {
      auto ids = m.InstanceIds();
      Fail(pointer, "unknown instance " + Quote(e.instance) + " in " + Quote(e.ToString()) +
                        DidYouMean(e.instance, ids) + "; instances: " + QuotedList(ids));
      return nullptr;
    }
    const PluginInfo* info = PluginOf(e.instance);
    if (info == nullptr) return nullptr;  // unknown plugin, already reported
    const PortInfo* port = info->FindPort(e.port);
    const auto same_dir = info->PortNames(want);
    const std::string dir_word = want == PortDirection::kOutput ? "outputs" : "inputs";
    if (port == nullptr) {
      Fail(pointer, Describe(e.instance) + " has no port " + Quote(e.port) + DidYouMean(e.port, same_dir) + "; its " +
                        dir_word + ": " + QuotedList(same_dir));
      return nullptr;
    }
    if (port->direction != want) {
      Fail(pointer, Quote(e.ToString()) + " is an " + std::string(ToString(port->direction)) + ", but \"" + key +
                        "\" must name an " + std::string(ToString(want)) + "; " + Describe(e.instance) + " " +
                        dir_word + ": " + QuotedList(same_dir));
      return nullptr;
    }
    return port;
  }

  /// One message when "from" names an input and "to" an output.
  bool Swapped(const ConnectionDecl& c) {
    const PluginInfo* a = PluginOf(c.from.instance);
    const PluginInfo* b = PluginOf(c.to.instance);
    const PortInfo* pa = a ? a->FindPort(c.from.port) : nullptr;
    const PortInfo* pb = b ? b->FindPort(c.to.port) : nullptr;
    if (pa == nullptr || pb == nullptr || pa->direction != PortDirection::kInput ||
        pb->direction != PortDirection::kOutput) {
      return false;
    }
    Fail(c.Pointer(), "\"from\" and \"to\" are swapped: " + Quote(c.from.ToString()) + " is an input and " +
                          Quote(c.to.ToString()) + " an output; write {\"from\": " + Quote(c.to.ToString()) +
                          ", \"to\": " + Quote(c.from.ToString()) + "}");
    return true;
  }

  std::string ProcessOf(std::string_view id) const { return m.ProcessOf(id); }

  static std::string Secs(double s) { return s > 0 ? json(s).dump() + " s" : std::string("none"); }

  /// Request/offer compatibility of one dds connection's two ends, as DDS matches them: a
  /// mismatch would leave the reader silently without data, so it is refused here.
  void QosCompatible(const ConnectionDecl& c) {
    const QosEnd& w = c.qos_spec.writer;
    const QosEnd& r = c.qos_spec.reader;
    const std::string where = c.Pointer() + "/qos";
    const std::string on = "incompatible QoS on topic " + Quote(c.topic) + ": ";
    if (r.reliability == Reliability::kReliable && w.reliability == Reliability::kBestEffort) {
      Fail(where, on + "the reader requests \"reliable\" but the writer offers \"best_effort\"; make the writer "
                       "\"reliable\" or let the reader accept \"best_effort\"");
    }
    if (r.durability == Durability::kTransientLocal && w.durability == Durability::kVolatile) {
      Fail(where, on + "the reader requests \"transient_local\" durability but the writer offers \"volatile\"; "
                       "make the writer \"transient_local\" or the reader \"volatile\"");
    }
    if (r.deadline_s > 0 && (w.deadline_s <= 0 || w.deadline_s > r.deadline_s)) {
      Fail(where, on + "the reader requests a deadline of " + Secs(r.deadline_s) + " but the writer offers " +
                      Secs(w.deadline_s) + "; the writer's deadline must be at most the reader's");
    }
    if (r.liveliness_lease_s > 0 && (w.liveliness_lease_s <= 0 || w.liveliness_lease_s > r.liveliness_lease_s)) {
      Fail(where, on + "the reader requests a liveliness lease of " + Secs(r.liveliness_lease_s) +
                      " but the writer offers " + Secs(w.liveliness_lease_s) +
                      "; the writer's lease must be at most the reader's");
    }
  }

  /// One topic carries one type from one writer port with one writer QoS.
  void TopicShared(const ConnectionDecl& c, const PortInfo* from) {
    auto [it, fresh] = topic_owner.emplace(c.topic, c.index);
    if (fresh) return;
    const ConnectionDecl& first = m.connections[it->second];
    const std::string at = " (/connections/" + std::to_string(first.index) + ")";
    const PortInfo* first_from = FromPort(first);
    if (from != nullptr && first_from != nullptr && from->type != first_from->type) {
      Fail(c.Pointer() + "/topic", "topic " + Quote(c.topic) + " already carries " + first_from->type + " from " +
                                       Quote(first.from.ToString()) + at + " but " + Quote(c.from.ToString()) +
                                       " writes " + from->type + "; a topic has one type, choose another topic name");
    } else if (first.from.ToString() != c.from.ToString()) {
      Fail(c.Pointer() + "/topic", "topic " + Quote(c.topic) + " is already written by " +
                                       Quote(first.from.ToString()) + at +
                                       "; a topic has one writer port, choose "
                                       "another topic name for " +
                                       Quote(c.from.ToString()));
    } else if (!(first.qos_spec.writer == c.qos_spec.writer)) {
      Fail(c.Pointer() + "/qos", "the writer QoS of " + Quote(c.from.ToString()) + " on topic " + Quote(c.topic) +
                                     " differs from the one given at /connections/" + std::to_string(first.index) +
                                     "; one writer port on one topic has one QoS");
    }
  }

  const PortInfo* FromPort(const ConnectionDecl& c) const {
    const PluginInfo* p = PluginOf(c.from.instance);
    return p ? p->FindPort(c.from.port) : nullptr;
  }

  void Connections() {
    std::map<std::string, std::size_t> writer_of;
    valid_connection.assign(m.connections.size(), false);
    for (const auto& c : m.connections) targeted.insert(c.to.ToString());
    for (const auto& c : m.connections) {
      if (ambiguous.count(c.from.instance) != 0 || ambiguous.count(c.to.instance) != 0) continue;
      if (Swapped(c)) continue;
      const PortInfo* from = End(c, c.from, PortDirection::kOutput, "from");
      const PortInfo* to = End(c, c.to, PortDirection::kInput, "to");
      valid_connection[c.index] = from != nullptr && to != nullptr;
      if (from != nullptr && to != nullptr && to->type != kAnyTypeName && from->type != to->type) {
        Fail(c.Pointer(), "type mismatch: " + Quote(c.from.ToString()) + " is " + from->type + " but " +
                              Quote(c.to.ToString()) + " is " + to->type +
                              OutputsOfType(c.to.instance, to->type, true));
      }
      if (to != nullptr) {
        auto [it, fresh] = writer_of.emplace(c.to.ToString(), c.index);
        if (!fresh) {
          Fail(c.Pointer() + "/to", "input " + Quote(c.to.ToString()) + " already has a writer (" +
                                        Quote(m.connections[it->second].from.ToString()) + " at /connections/" +
                                        std::to_string(it->second) + "); an input takes exactly one connection");
        }
      }
      if (c.policy == Policy::kLatest && c.depth != 1) {
        Fail(c.Pointer() + "/depth",
             "\"depth\" applies to the \"queue\" policy only; add \"policy\": \"queue\" or remove \"depth\"");
      }
      const std::string pf = ProcessOf(c.from.instance);
      const std::string pt = ProcessOf(c.to.instance);
      if (c.transport == Transport::kIntra && pf != pt && c.from.instance != kRuntimeInstanceId &&
          c.to.instance != kRuntimeInstanceId) {
        Fail(c.Pointer() + "/transport",
             "connection " + Quote(c.Label()) + " crosses from process " + Quote(pf.empty() ? "(default)" : pf) +
                 " to " + Quote(pt.empty() ? "(default)" : pt) + "; it needs \"transport\": \"dds\"");
      }
      if (c.transport == Transport::kDds && c.topic.empty()) {
        Fail(c.Pointer(), "a \"dds\" connection needs a \"topic\", e.g. \"topic\": " +
                              Quote("rsoi/" + c.from.instance + "/" + c.from.port));
      }
      if (c.transport == Transport::kDds && !c.topic.empty()) {
        QosCompatible(c);
        TopicShared(c, from);
      }
      if (c.transport == Transport::kDds &&
          (c.from.instance == kRuntimeInstanceId || c.to.instance == kRuntimeInstanceId)) {
        Fail(c.Pointer() + "/transport",
             "the runtime's ports are in every process and connect within one; use "
             "\"transport\": \"intra\" for " +
                 Quote(c.Label()));
      }
      if (c.transport == Transport::kIntra && (!c.topic.empty() || !c.qos.is_null())) {
        Fail(c.Pointer() + (c.topic.empty() ? "/qos" : "/topic"),
             "\"topic\" and \"qos\" apply to \"transport\": \"dds\" only; add \"transport\": \"dds\" or remove them");
      }
    }
    CheckRos2Endpoints(m, plugin_of, targeted, out);
    for (const auto& e : m.ros2) targeted.insert(e.port.ToString());  // a subscribed input has its source
    CheckRemoteInputs(m, plugin_of, targeted, out);
    for (const auto& inst : m.instances) {
      for (const auto& name : inst.remote_inputs) targeted.insert(inst.id + "." + name);  // fed from outside
    }
    for (const auto& inst : m.instances) {
      const PluginInfo* info = plugin_of[inst.index];
      if (info == nullptr) continue;
      for (const auto& p : info->ports) {
        if (p.direction != PortDirection::kInput || !p.required) continue;
        // An input some connection tries to reach has its error there already.
        if (targeted.count(inst.id + "." + p.name) == 0 && ambiguous.count(inst.id) == 0) {
          Fail(inst.Pointer(),
               "required input " + Quote(inst.id + "." + p.name) + " (" +
                   (p.type == kAnyTypeName ? std::string("any type") : p.type) +
                   ") is not connected; add a connection {\"from\": \"<instance>.<output>\", \"to\": \"" + inst.id +
                   "." + p.name + "\"}" + OutputsOfType(inst.id, p.type, true));
        }
      }
    }
  }

  /// " (outputs of type T: a.x, b.y)" — the candidates a user probably meant.
  std::string OutputsOfType(const std::string& near_instance, const std::string& type, bool exclude = false) const {
    std::vector<std::string> found;
    for (const auto& inst : m.instances) {
      const PluginInfo* info = plugin_of[inst.index];
      if (info == nullptr || (exclude && inst.id == near_instance)) continue;
      for (const auto& p : info->ports) {
        if (p.direction == PortDirection::kOutput && (type == kAnyTypeName || p.type == type)) {
          found.push_back(inst.id + "." + p.name);
        }
      }
    }
    if (found.empty()) return "";
    return type == kAnyTypeName ? "; outputs that could feed it: " + QuotedList(found, 6)
                                : "; outputs of type " + type + ": " + QuotedList(found, 6);
  }

  void Cycles() {
    std::vector<GraphEdge> edges;
    for (const auto& c : m.connections) {
      const InstanceDecl* a = m.FindInstance(c.from.instance);
      const InstanceDecl* b = m.FindInstance(c.to.instance);
      if (a == nullptr || b == nullptr || c.delay || c.transport != Transport::kIntra || !valid_connection[c.index]) {
        continue;
      }
      edges.push_back({a->index, b->index, c.index});
    }
    const auto cycle = FindCycle(m.instances.size(), edges);
    if (cycle.empty()) return;
    std::vector<std::string> labels;
    std::vector<std::string> pointers;
    for (std::size_t id : cycle) {
      labels.push_back(m.connections[id].Label());
      pointers.push_back(m.connections[id].Pointer());
    }
    const std::string loop = fmt::format("{}", fmt::join(labels, ", "));
    const std::string where = fmt::format("{}", fmt::join(pointers, ", "));
    Fail("/connections",
         "cycle without a unit delay: " + loop + " (" + where + "); mark one of these connections \"delay\": 1");
  }

  void Triggered(const std::vector<TriggerSpec>& triggers) {
    for (const auto& inst : m.instances) {
      const auto& t = triggers[inst.index];
      if (t.kind != TriggerSpec::Kind::kOnInput || plugin_of[inst.index] == nullptr) continue;
      const PortInfo* p = plugin_of[inst.index]->FindPort(t.port);
      if (p == nullptr || p->direction != PortDirection::kInput || p->required) continue;  // required: reported
      bool connected = false;
      for (const auto& c : m.connections) connected = connected || c.to.ToString() == inst.id + "." + t.port;
      for (const auto& e : m.ros2) connected = connected || e.port.ToString() == inst.id + "." + t.port;
      if (!connected) {
        Fail(inst.Pointer() + (inst.trigger ? "/trigger/on_input" : ""),
             Quote(inst.id) + " is triggered on input " + Quote(t.port) +
                 ", which is not connected, so it would never run; "
                 "connect an output to " +
                 Quote(inst.id + "." + t.port) + " or give it a periodic trigger {\"rate_hz\": ...}");
      }
    }
  }

  std::string Modes() {
    if (!m.modes.present) {
      if (options.mode) Fail("", "--mode " + Quote(*options.mode) + " given, but the manifest declares no \"modes\"");
      return "";
    }
    std::vector<std::string> names;
    for (const auto& [name, members] : m.modes.sets) names.push_back(name);
    const auto ids = m.InstanceIds();
    for (const auto& [name, members] : m.modes.sets) {
      for (std::size_t i = 0; i < members.size(); ++i) {
        if (m.FindInstance(members[i]) == nullptr) {
          Fail("/modes/sets/" + PointerToken(name) + "/" + std::to_string(i), "unknown instance " + Quote(members[i]) +
                                                                                  DidYouMean(members[i], ids) +
                                                                                  "; instances: " + QuotedList(ids));
        }
      }
    }
    auto check = [&](const std::string& mode, const std::string& pointer, const std::string& what) {
      if (m.modes.sets.count(mode) == 0) {
        Fail(pointer, what + Quote(mode) + DidYouMean(mode, names) + "; modes: " + QuotedList(names));
        return false;
      }
      return true;
    };
    check(m.modes.initial, "/modes/initial", "unknown mode ");
    for (const auto& s : m.modes.schedule) {
      check(s.mode, "/modes/schedule/" + std::to_string(s.index) + "/mode", "unknown mode ");
    }
    if (options.mode) {
      if (!check(*options.mode, "", "--mode: unknown mode ")) return "";
      return *options.mode;
    }
    return m.modes.initial;
  }

  /// record.ports: each an output port of an instance.
  void Record() {
    for (std::size_t i = 0; i < m.record.ports.size(); ++i) {
      const Endpoint& e = m.record.ports[i];
      const std::string pointer = "/record/ports/" + std::to_string(i);
      if (m.FindInstance(e.instance) == nullptr) {
        auto ids = m.InstanceIds();
        Fail(pointer, "unknown instance " + Quote(e.instance) + " in " + Quote(e.ToString()) +
                          DidYouMean(e.instance, ids) + "; instances: " + QuotedList(ids));
        continue;
      }
      const PluginInfo* info = PluginOf(e.instance);
      if (info == nullptr) continue;  // unknown plugin, already reported
      const PortInfo* port = info->FindPort(e.port);
      const auto outputs = info->PortNames(PortDirection::kOutput);
      if (port == nullptr || port->direction != PortDirection::kOutput) {
        Fail(pointer, Describe(e.instance) + " has no output " + Quote(e.port) + DidYouMean(e.port, outputs) +
                          " to record; its outputs: " + QuotedList(outputs));
      }
    }
  }

  /// security.processes: each a process of the manifest ("default" for instances without one).
  void Security() {
    std::vector<std::string> processes = m.Processes();
    if (processes.empty() ||
        std::any_of(m.instances.begin(), m.instances.end(), [](const InstanceDecl& i) { return i.process.empty(); }))
      processes.push_back("default");
    for (const auto& [name, files] : m.security.processes) {
      if (std::find(processes.begin(), processes.end(), name) != processes.end()) continue;
      Fail("/security/processes/" + name,
           "unknown process " + Quote(name) + DidYouMean(name, processes) + "; processes: " + QuotedList(processes));
    }
  }

  void Clock() {
    if (m.clock == ClockKind::kSim && !m.duration_s && !options.duration_s) {
      Fail("",
           "the sim clock runs as fast as possible and needs an end: add \"duration\" (seconds) or pass --duration");
    }
  }
};

}  // namespace

std::optional<ValidatedDeployment> CheckSemantics(Manifest manifest, PluginRegistry registry,
                                                  const ValidationOptions& options, Diagnostics& out) {
  const std::size_t before = out.size();
  Checker check{manifest, registry, options, out, {}, {}};
  check.Instances();
  check.Configs(manifest.instances);
  auto triggers = check.Triggers();
  check.Connections();
  check.Cycles();
  check.Triggered(triggers);
  std::string mode = check.Modes();
  check.Record();
  check.Security();
  check.Clock();
  if (out.size() != before) return std::nullopt;

  ValidatedDeployment v;
  v.plugin_of = check.plugin_of;
  v.manifest = std::move(manifest);
  v.registry = std::move(registry);
  // plugin_of points into the registry's map, whose nodes survive the move.
  v.trigger_of = std::move(triggers);
  v.start_mode = std::move(mode);
  return v;
}

}  // namespace rsoi::framework::detail
