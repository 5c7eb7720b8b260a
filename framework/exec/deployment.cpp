#include "exec/deployment.hpp"
#include "exec/runtime_component.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <spdlog/spdlog.h>

#include "common/text.hpp"
#include "graph/graph.hpp"
#include "transport/dds/dds_transport.hpp"

namespace rsoi::framework {

namespace fs = std::filesystem;
using rsoi::detail::ComponentAccess;
using rsoi::detail::PortAccess;

std::uint64_t DeriveSeed(std::uint64_t manifest_seed, std::string_view instance_id) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (char c : instance_id) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  std::uint64_t z = manifest_seed + 0x9E3779B97F4A7C15ull * (h | 1);  // SplitMix64 finaliser
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Deployment::Deployment(ValidatedDeployment validated, RunOptions options)
    : v_(std::move(validated)), options_(std::move(options)) {
  const Manifest& m = v_.manifest;
  output_dir_ = !options_.output_dir.empty() ? options_.output_dir
                : !m.output_dir.empty()      ? m.output_dir
                                             : (fs::path("out") / m.name).string();
  // Processes of one deployment on one host must not overwrite each other's artefacts (an explicit
  // --out is taken as given).
  if (options_.output_dir.empty() && !options_.process.empty() && m.Processes().size() > 1)
    output_dir_ = (fs::path(output_dir_) / options_.process).string();
  processes_ = m.Processes();
  const std::optional<double> duration = options_.duration_s ? options_.duration_s : m.duration_s;
  end_ns_ = duration ? FromSeconds(*duration) : 0;
  data_dirs_ = DataSearchPath(m.path.parent_path());
}

Deployment::~Deployment() {
  // Components first (an any-type input frees its sample through its channel's type), then the
  // channels (their slots were made by writer libraries), then the libraries.
  instances_.clear();
  runtime_.reset();
  recorder_.reset();  // its slots hold values made by the plugins' libraries
  channels_.clear();
  mode_bus_.reset();
  remote_readers_.clear();
  remote_writers_.clear();
  transport_.reset();
  ros2_readers_.clear();
  ros2_writers_.clear();
  ros2_.reset();
  libraries_.clear();
}

Instance* Deployment::FindInstance(std::string_view id) const {
  for (const auto& i : instances_) {
    if (i && i->id() == id) return i.get();
  }
  return nullptr;
}

namespace {

/// Which processes the manifest names ("" for instances without one), and which one to run.
void CheckProcess(const Manifest& m, const RunOptions& options) {
  std::vector<std::string> names;
  for (const auto& inst : m.instances) {
    if (std::find(names.begin(), names.end(), inst.process) == names.end()) names.push_back(inst.process);
  }
  std::vector<std::string> shown;
  for (const auto& n : names) shown.push_back(n.empty() ? "(default)" : n);
  if (options.process.empty()) {
    if (names.size() > 1) {
      std::string hint;
      for (const auto& n : names) {
        if (!n.empty()) hint += (hint.empty() ? "" : "; ") + ("rsoi run " + m.file + " --process " + n);
      }
      throw SetupError(Error(m.file, "",
                             "the deployment is split over " + std::to_string(names.size()) + " processes (" +
                                 QuotedList(shown) + "); start one rsoi per process: " + hint +
                                 (std::find(names.begin(), names.end(), "") != names.end()
                                      ? " (instances without \"process\" belong to none of them: give them one)"
                                      : "")));
    }
    return;
  }
  if (std::find(names.begin(), names.end(), options.process) == names.end()) {
    throw SetupError(Error(m.file, "",
                           "--process " + Quote(options.process) + " names no process of this manifest" +
                               DidYouMean(options.process, m.Processes()) + " (processes: " + QuotedList(shown) + ")"));
  }
  if (names.size() > 1 && m.clock == ClockKind::kSim) {
    throw SetupError(Error(m.file, "/clock",
                           "a deployment split over processes needs \"clock\": \"real\" (each process "
                           "would run its own virtual time as fast as it can); got \"sim\""));
  }
}

bool NeedsTransport(const ValidatedDeployment& v, const std::string& process) {
  const Manifest& m = v.manifest;
  if (!process.empty() && m.modes.present && m.Processes().size() > 1) return true;
  for (const auto& c : m.connections) {
    if (c.transport != Transport::kDds) continue;
    if (process.empty() || m.ProcessOf(c.from.instance) == process || m.ProcessOf(c.to.instance) == process)
      return true;
  }
  return false;
}

/// "rsoi.msg.Wrench/1" -> {"rsoi.msg.Wrench", 1}.
std::pair<std::string, int> SplitType(const std::string& full) {
  const auto slash = full.rfind('/');
  if (slash == std::string::npos) return {full, 0};
  return {full.substr(0, slash), std::stoi(full.substr(slash + 1))};
}

}  // namespace

std::unique_ptr<Deployment> Deployment::Create(ValidatedDeployment validated, RunOptions options) {
  CheckProcess(validated.manifest, options);
  std::unique_ptr<Deployment> d(new Deployment(std::move(validated), std::move(options)));
  d->Load();
  d->Wire();
  d->WireRos2();
  d->SetUpRecording();
  d->BuildGroups();
  return d;
}

void Deployment::Load() {
  const Manifest& m = v_.manifest;
  std::map<std::string, std::shared_ptr<PluginLibrary>> libraries;
  Diagnostics problems;
  for (const auto& inst : m.instances) {
    if (!options_.process.empty() && inst.process != options_.process) {
      instances_.push_back(nullptr);  // runs in another process
      continue;
    }
    const PluginInfo& info = *v_.plugin_of[inst.index];
    try {
      auto& lib = libraries[info.name];
      if (!lib) lib = PluginLibrary::Load(info);
      LoadedComponent loaded;
      loaded.library = lib;
      loaded.component = lib->Create();
      instances_.push_back(std::make_unique<Instance>(inst, info, std::move(loaded)));
    } catch (const LoadError& e) {
      problems.push_back(Error(m.file, inst.Pointer() + "/plugin", e.what()));
      libraries.erase(info.name);
    }
  }
  if (!problems.empty()) throw SetupError(problems);
  for (auto& [name, lib] : libraries) libraries_.push_back(lib);
  runtime_ = std::make_unique<RuntimeComponent>();
}

bool Deployment::LocalEnd(const Endpoint& e, const Endpoint& other) const {
  // The runtime's ports are in every process: local with their peer.
  const Endpoint& who = e.instance == kRuntimeInstanceId ? other : e;
  if (who.instance == kRuntimeInstanceId) return true;
  const InstanceDecl* d = v_.manifest.FindInstance(who.instance);
  return d != nullptr && Local(d->index);
}

void Deployment::Wire() {
  const Manifest& m = v_.manifest;
  if (NeedsTransport(v_, options_.process)) {
    try {
      transport_ =
          CreateDdsTransport(options_.domain_id.value_or(m.domain_id), options_.partition.value_or(m.partition));
    } catch (const std::exception& e) {
      throw SetupError(Error(m.file, "", e.what()));
    }
  }
  remote_writer_of_.assign(m.connections.size(), nullptr);
  remote_reader_of_.assign(m.connections.size(), nullptr);
  auto port_of = [&](const Endpoint& e) -> PortBase* {
    Component* c = e.instance == kRuntimeInstanceId ? static_cast<Component*>(runtime_.get())
                                                    : &FindInstance(e.instance)->component();
    return c->FindPort(e.port);
  };
  for (const auto& c : m.connections) {
    const bool from_local = LocalEnd(c.from, c.to);
    const bool to_local = LocalEnd(c.to, c.from);
    if (c.transport == Transport::kDds || !from_local || !to_local) {
      channels_.push_back(nullptr);
      if (from_local || to_local) WireRemote(c, from_local, to_local);
      continue;
    }
    auto* out = dynamic_cast<OutputPortBase*>(port_of(c.from));
    auto* in = dynamic_cast<InputPortBase*>(port_of(c.to));
    if (out == nullptr || in == nullptr) {
      throw SetupError(
          Error(m.file, c.Pointer(), "internal: ports of " + Quote(c.Label()) + " not found after validation"));
    }
    const TypeOps& type = *PortAccess::DeclaredType(*out);
    const TypeOps* want = PortAccess::DeclaredType(*in);
    if (want != nullptr && (std::string_view(want->name) != type.name || want->version != type.version)) {
      throw SetupError(Error(m.file, c.Pointer(),
                             "type mismatch in the compiled plugins: " + Quote(c.from.ToString()) + " writes " +
                                 FullTypeName(type.name, type.version) + " but " + Quote(c.to.ToString()) + " reads " +
                                 FullTypeName(want->name, want->version)));
    }
    auto ch = std::make_unique<IntraChannel>(type, c.policy, c.depth, c.delay);
    PortAccess::AddWriter(*out, ch.get());
    PortAccess::BindReader(*in, ch.get(), c.max_age_s > 0 ? FromSeconds(c.max_age_s) : 0);
    channels_.push_back(std::move(ch));
  }
}

void Deployment::WireRemote(const ConnectionDecl& c, bool from_local, bool to_local) {
  const Manifest& m = v_.manifest;
  // The type comes from the writer's plugin.json (validated against the compiled ports at load),
  // so an any-type reader learns it although the writer is in another process.
  const InstanceDecl* writer = m.FindInstance(c.from.instance);
  const PortInfo* wport = writer ? v_.plugin_of[writer->index]->FindPort(c.from.port) : nullptr;
  if (wport == nullptr || transport_ == nullptr) {
    throw SetupError(Error(m.file, c.Pointer(), "internal: " + Quote(c.Label()) + " has no writer port or transport"));
  }
  const auto [type_name, type_version] = SplitType(wport->type);
  if (!transport_->Supports(type_name, type_version)) {
    throw SetupError(
        Error(m.file, c.Pointer() + "/transport",
              Quote(c.from.ToString()) + " writes " + wport->type +
                  ", which has no DDS wire format (only the standard rsoi.msg types do); keep it \"intra\""));
  }
  try {
    if (from_local) {
      const std::string key = c.from.ToString() + "@" + c.topic;
      auto it = writer_by_port_topic_.find(key);
      if (it == writer_by_port_topic_.end()) {
        remote_writers_.push_back(transport_->CreateWriter(c.topic, type_name, type_version, c.qos_spec));
        it = writer_by_port_topic_.emplace(key, remote_writers_.back().get()).first;
        auto* out = dynamic_cast<OutputPortBase*>(FindInstance(c.from.instance)->component().FindPort(c.from.port));
        PortAccess::AddWriter(*out, it->second);
      }
      remote_writer_of_[c.index] = it->second;
    }
    if (to_local) {
      remote_readers_.push_back(transport_->CreateReader(c.topic, type_name, type_version, c.qos_spec));
      RemoteReader* reader = remote_readers_.back().get();
      remote_reader_of_[c.index] = reader;
      // Staleness: the connection's max_age, else the deadline the reader requests, else its lease.
      const double max_age = c.max_age_s > 0                    ? c.max_age_s
                             : c.qos_spec.reader.deadline_s > 0 ? c.qos_spec.reader.deadline_s
                                                                : c.qos_spec.reader.liveliness_lease_s;
      auto* in = dynamic_cast<InputPortBase*>(FindInstance(c.to.instance)->component().FindPort(c.to.port));
      PortAccess::BindReader(*in, reader, max_age > 0 ? FromSeconds(max_age) : 0);
    }
  } catch (const std::runtime_error& e) {
    throw SetupError(Error(m.file, c.Pointer() + "/topic", e.what()));
  }
}

void Deployment::SetUpRecording() {
  const Manifest& m = v_.manifest;
  if (!options_.record && !m.record.present) return;
  // The manifest's record section, with what the command line gives on top.
  RecordOptions ro;
  if (m.record.present) {
    ro.path = (fs::path(output_dir_) / m.record.file).string();
    for (const auto& p : m.record.ports) ro.ports.push_back(p.ToString());
    ro.compression = mcap::ParseCompression(m.record.compression);
    ro.chunk_size = m.record.chunk_kib * 1024;
    ro.queue_depth = m.record.queue_depth;
    ro.critical = m.record.critical;
  }
  if (options_.record) {
    const RecordOptions& cli = *options_.record;
    if (!cli.path.empty()) ro.path = cli.path;
    if (cli.compression_set) ro.compression = cli.compression;
    if (cli.chunk_size_set) ro.chunk_size = cli.chunk_size;
    ro.critical = ro.critical || cli.critical;
  }
  if (ro.path.empty()) return;
  // The output directory is made for a recording inside it; a --record path is taken as given.
  if (!options_.record || options_.record->path.empty()) fs::create_directories(fs::path(ro.path).parent_path());
  ro.lossless = m.clock == ClockKind::kSim;
  record_critical_ = ro.critical;
  record_path_ = ro.path;
  recorder_ = std::make_unique<Recorder>(ro, [this, path = ro.path, critical = ro.critical](const std::string& what) {
    spdlog::error("recording {} failed: {}{}", path, what,
                  critical ? "; stopping (the recording is critical)" : "; the run goes on unrecorded");
    if (!critical) return;
    std::lock_guard<std::mutex> guard(report_mutex_);
    if (!critical_stop_.exchange(true)) stop_reason_ = "the recording " + path + " failed: " + what;
  });
  // One stream per output port: those the record section names, else every one that feeds a
  // connection from this process (a port feeding three connections is recorded once).
  std::vector<Endpoint> ports;
  if (!ro.ports.empty()) {
    for (const auto& p : ro.ports) ports.push_back({p.substr(0, p.find('.')), p.substr(p.find('.') + 1)});
  } else {
    for (const auto& c : m.connections) ports.push_back(c.from);
  }
  std::set<std::string> tapped;
  for (const auto& e : ports) {
    if (e.instance == kRuntimeInstanceId) continue;
    const InstanceDecl* d = m.FindInstance(e.instance);
    if (d == nullptr || !Local(d->index) || !tapped.insert(e.ToString()).second) continue;
    auto* out = dynamic_cast<OutputPortBase*>(FindInstance(e.instance)->component().FindPort(e.port));
    const TypeOps* type = out ? PortAccess::DeclaredType(*out) : nullptr;
    if (type == nullptr || !Recorder::Recordable(*type)) {
      spdlog::warn("not recording {}: {} has neither a ROS 2 mapping nor a field list", e.ToString(),
                   type ? FullTypeName(type->name, type->version) : std::string("its type"));
      continue;
    }
    // The ring holds RecordOptions::queue_seconds of the port's writes (on-input ports: as 1 kHz).
    const TriggerSpec& trigger = v_.trigger_of[d->index];
    const double rate = trigger.kind == TriggerSpec::Kind::kPeriodic ? trigger.rate_hz : 1000.0;
    PortAccess::AddWriter(*out, recorder_->AddStream(RosTopicName(e.instance, e.port), *type, rate));
  }
  std::ostringstream manifest_text;
  manifest_text << std::ifstream(m.path).rdbuf();
  try {
    recorder_->Start({{"version", RSOI_VERSION},
                      {"manifest_file", m.file},
                      {"manifest", manifest_text.str()},
                      {"clock", m.clock == ClockKind::kSim ? "sim" : "real"},
                      {"seed", std::to_string(m.seed)},
                      {"process", options_.process}});
  } catch (const std::exception& e) {
    throw SetupError(Error(m.file, "", std::string("--record: ") + e.what()));
  }
}

std::size_t Deployment::GroupFor(double rate_hz) {
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    if (groups_[g].rate_hz == rate_hz) return g;
  }
  RateGroup g;
  g.rate_hz = rate_hz;
  g.period_ns = std::max<TimeNs>(1, FromSeconds(1.0 / rate_hz));
  groups_.push_back(std::move(g));
  return groups_.size() - 1;
}

std::size_t Deployment::GroupOf(std::size_t i) {
  // An on_input instance runs in the group of the periodic instance that drives its trigger
  // (following chains of on_input instances); with no such writer (the runtime's mode_ack, or a
  // loop of triggers) it runs in the fastest group.
  const Manifest& m = v_.manifest;
  std::size_t current = i;
  for (std::size_t hops = 0; hops <= m.instances.size(); ++hops) {
    const TriggerSpec& t = v_.trigger_of[current];
    if (t.kind == TriggerSpec::Kind::kPeriodic) return GroupFor(t.rate_hz);
    const InstanceDecl* writer = nullptr;
    for (const auto& c : m.connections) {
      if (c.to.instance == m.instances[current].id && c.to.port == t.port) writer = m.FindInstance(c.from.instance);
    }
    if (writer == nullptr || !Local(writer->index)) break;
    current = writer->index;
  }
  return groups_.empty() ? GroupFor(1000.0) : 0;
}

void Deployment::BuildGroups() {
  const Manifest& m = v_.manifest;
  const std::size_t n = m.instances.size();
  // Periodic groups first, fastest first, so ties in time run high rates first.
  std::vector<double> rates;
  for (std::size_t i = 0; i < n; ++i) {
    if (Local(i) && v_.trigger_of[i].kind == TriggerSpec::Kind::kPeriodic) rates.push_back(v_.trigger_of[i].rate_hz);
  }
  std::sort(rates.begin(), rates.end(), std::greater<>());
  rates.erase(std::unique(rates.begin(), rates.end()), rates.end());
  for (double r : rates) (void)GroupFor(r);
  group_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (Local(i)) group_of_[i] = GroupOf(i);
  }

  std::vector<GraphEdge> edges;
  for (const auto& c : m.connections) {
    const InstanceDecl* a = m.FindInstance(c.from.instance);
    const InstanceDecl* b = m.FindInstance(c.to.instance);
    if (a && b && channels_[c.index] && !c.delay && group_of_[a->index] == group_of_[b->index]) {
      edges.push_back({a->index, b->index, c.index});
    }
  }
  const auto order = TopologicalOrder(n, edges);
  for (std::size_t i : order) {
    if (!Local(i)) continue;
    RateGroup& g = groups_[group_of_[i]];
    Member member{instances_[i].get(), i, nullptr, nullptr};
    const TriggerSpec& t = v_.trigger_of[i];
    for (const auto& c : m.connections) {
      if (c.to.instance != m.instances[i].id) continue;
      if (RemoteReader* r = remote_reader_of_[c.index]) r->SetClock(&g.now);
      if (t.kind == TriggerSpec::Kind::kOnInput && c.to.port == t.port) {
        member.trigger = channels_[c.index].get();
        member.remote_trigger = remote_reader_of_[c.index];
      }
    }
    for (const auto& e : m.ros2) {
      RemoteReader* r = ros2_readers_.empty() ? nullptr : ros2_readers_[e.index].get();
      if (r == nullptr || e.port.instance != m.instances[i].id) continue;
      r->SetClock(&g.now);
      if (t.kind == TriggerSpec::Kind::kOnInput && e.port.port == t.port) member.remote_trigger = r;
    }
    ComponentAccess::Setup(instances_[i]->component(), m.instances[i].id, this, &g.now,
                           t.kind == TriggerSpec::Kind::kPeriodic ? g.period_ns : 0,
                           DeriveSeed(m.seed, m.instances[i].id));
    g.members.push_back(member);
  }
  for (const auto& c : m.connections) {
    const InstanceDecl* a = m.FindInstance(c.from.instance);
    if (c.delay && a != nullptr && channels_[c.index])
      groups_[group_of_[a->index]].delayed.push_back(channels_[c.index].get());
  }
  if (transport_ && v_.manifest.modes.present && !options_.process.empty() && processes_.size() > 1) {
    mode_bus_ = transport_->CreateModeBus();
  }
  ComponentAccess::Setup(*runtime_, std::string(kRuntimeInstanceId), this, &now_, 0, 0);
  for (const auto& inst : instances_) {
    if (!inst) continue;
    inst->set_fault_handler([this](Instance& failed) {
      if (!failed.critical()) return;
      std::lock_guard<std::mutex> guard(report_mutex_);
      if (!critical_stop_.exchange(true)) {
        stop_reason_ = "critical instance '" + failed.id() + "' failed: " + failed.stats().last_error;
      }
    });
  }
}

void Deployment::Log(const std::string& instance_id, LogLevel level, std::string_view message) {
  switch (level) {
    case LogLevel::kDebug:
      spdlog::debug("[{}] {}", instance_id, message);
      break;
    case LogLevel::kInfo:
      spdlog::info("[{}] {}", instance_id, message);
      break;
    case LogLevel::kWarn:
      spdlog::warn("[{}] {}", instance_id, message);
      break;
    case LogLevel::kError:
      spdlog::error("[{}] {}", instance_id, message);
      break;
  }
}

}  // namespace rsoi::framework
