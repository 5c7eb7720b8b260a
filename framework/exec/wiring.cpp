#include "exec/wiring.hpp"

#include <algorithm>
#include <cstdlib>

#include <spdlog/spdlog.h>

#include "common/text.hpp"
#include "transport/dds/dds_transport.hpp"

namespace rsoi::framework {

using rsoi::detail::PortAccess;

namespace {

/// "rsoi.msg.Wrench/1" -> {"rsoi.msg.Wrench", 1}.
std::pair<std::string, int> SplitType(const std::string& full) {
  const auto slash = full.rfind('/');
  if (slash == std::string::npos) return {full, 0};
  return {full.substr(0, slash), std::stoi(full.substr(slash + 1))};
}

/// --domain-id, else the manifest's domain_id, else ROS_DOMAIN_ID, else 0 (ROS 2's default).
int Ros2Domain(const Manifest& m, const NetworkOptions& o) {
  if (o.domain_id) return *o.domain_id;
  if (m.domain_id_given) return m.domain_id;
  if (const char* env = std::getenv("ROS_DOMAIN_ID"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    const long d = std::strtol(env, &end, 10);
    if (*end == '\0' && d >= 0 && d <= 232) return static_cast<int>(d);
    spdlog::warn("ROS_DOMAIN_ID={} is not a domain id (0-232); the ROS 2 endpoints use domain 0", env);
  }
  return 0;
}

/// Staleness of a remote input: the entry's max_age, else the deadline it requests, else its lease.
TimeNs MaxAge(double max_age_s, const QosDecl& qos) {
  const double s = max_age_s > 0               ? max_age_s
                   : qos.reader.deadline_s > 0 ? qos.reader.deadline_s
                                               : qos.reader.liveliness_lease_s;
  return s > 0 ? FromSeconds(s) : 0;
}

/// Real clock: the ticks hand their writes to each transport's publisher thread. Sim clock: the
/// tick writes (virtual time has no deadline to protect, and local readers then see a sample
/// within the write, so runs stay deterministic).
Handoff HandoffFor(ClockKind clock) { return clock == ClockKind::kReal ? Handoff::kThread : Handoff::kInline; }

}  // namespace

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

Wiring::Wiring(const ValidatedDeployment& v, const LocalInstances& local, Component& runtime,
               const std::string& process, const NetworkOptions& network)
    : v_(v), local_(local) {
  WireConnections(runtime, process, network);
  WireRos2(network);
}

Wiring::~Wiring() = default;

bool Wiring::LocalEnd(const Endpoint& e, const Endpoint& other) const {
  // The runtime's ports are in every process: local with their peer.
  const Endpoint& who = e.instance == kRuntimeInstanceId ? other : e;
  if (who.instance == kRuntimeInstanceId) return true;
  const InstanceDecl* d = v_.manifest.FindInstance(who.instance);
  return d != nullptr && local_.IsLocal(d->index);
}

void Wiring::WireConnections(Component& runtime, const std::string& process, const NetworkOptions& network) {
  const Manifest& m = v_.manifest;
  domain_id_ = network.domain_id.value_or(m.domain_id);
  partition_ = network.partition.value_or(m.partition);
  if (network.security) {
    identity_ = network.security->certificate;
    permissions_ = network.security->permissions;
  }
  if (NeedsTransport(v_, process)) {
    try {
      transport_ = CreateDdsTransport(domain_id_, partition_, HandoffFor(m.clock),
                                      network.security ? &*network.security : nullptr);
    } catch (const std::exception& e) {
      throw SetupError(Error(m.file, "", e.what()));
    }
  }
  remote_writer_of_.assign(m.connections.size(), nullptr);
  remote_reader_of_.assign(m.connections.size(), nullptr);
  auto port_of = [&](const Endpoint& e) -> PortBase* {
    Component* c = e.instance == kRuntimeInstanceId ? &runtime : &local_.Find(e.instance)->component();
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

void Wiring::WireRemote(const ConnectionDecl& c, bool from_local, bool to_local) {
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
        auto* out = dynamic_cast<OutputPortBase*>(local_.Find(c.from.instance)->component().FindPort(c.from.port));
        PortAccess::AddWriter(*out, it->second);
      }
      remote_writer_of_[c.index] = it->second;
    }
    if (to_local) {
      remote_readers_.push_back(transport_->CreateReader(c.topic, type_name, type_version, c.qos_spec));
      RemoteReader* reader = remote_readers_.back().get();
      remote_reader_of_[c.index] = reader;
      auto* in = dynamic_cast<InputPortBase*>(local_.Find(c.to.instance)->component().FindPort(c.to.port));
      PortAccess::BindReader(*in, reader, MaxAge(c.max_age_s, c.qos_spec));
    }
  } catch (const std::runtime_error& e) {
    std::string why = e.what();
    // DDS Security refuses an endpoint its permissions do not grant: say which grant is missing.
    if (!permissions_.empty() && why.find("Not Allowed By Security") != std::string::npos) {
      why += "; " + permissions_ + " grants no " +
             (from_local && !remote_writer_of_[c.index] ? "publication" : "subscription") + " of " + Quote(c.topic) +
             " in partition " + Quote(partition_) + " on domain " + std::to_string(domain_id_) +
             " (rsoi security init --domain-id/--partition writes permissions for the ones this run uses)";
    }
    throw SetupError(Error(m.file, c.Pointer() + "/topic", why));
  }
}

void Wiring::WireRos2(const NetworkOptions& network) {
  const Manifest& m = v_.manifest;
  ros2_writers_.resize(m.ros2.size());
  ros2_readers_.resize(m.ros2.size());
  const bool any = std::any_of(m.ros2.begin(), m.ros2.end(),
                               [&](const Ros2EndpointDecl& e) { return local_.Find(e.port.instance) != nullptr; });
  if (!any) return;
  const int domain = ros2_domain_ = Ros2Domain(m, network);
  try {
    ros2_ = CreateRos2Transport(domain, m.clock == ClockKind::kSim, HandoffFor(m.clock),
                                network.security ? &*network.security : nullptr);
  } catch (const std::exception& e) {
    throw SetupError(Error(m.file, "/ros2", e.what()));
  }
  for (const auto& e : m.ros2) {
    Instance* inst = local_.Find(e.port.instance);
    if (inst == nullptr) continue;
    const PortInfo* info = v_.plugin_of[inst->index()]->FindPort(e.port.port);
    const auto [type_name, version] = SplitType(info->type);
    PortBase* port = inst->component().FindPort(e.port.port);
    try {
      if (info->direction == PortDirection::kOutput) {
        auto w = ros2_->CreateWriter(e.RosName(), type_name, version, e.qos);
        PortAccess::AddWriter(*dynamic_cast<OutputPortBase*>(port), w.get());
        ros2_writers_[e.index] = std::move(w);
      } else {
        auto r = ros2_->CreateReader(e.RosName(), type_name, version, e.qos);
        PortAccess::BindReader(*dynamic_cast<InputPortBase*>(port), r.get(), MaxAge(e.max_age_s, e.qos));
        ros2_readers_[e.index] = std::move(r);
      }
    } catch (const std::runtime_error& err) {
      throw SetupError(Error(m.file, e.Pointer() + "/topic", err.what()));
    }
  }
  spdlog::info("ROS 2 endpoints on domain {}: {} published, {} subscribed", domain,
               std::count_if(ros2_writers_.begin(), ros2_writers_.end(), [](const auto& w) { return w != nullptr; }),
               std::count_if(ros2_readers_.begin(), ros2_readers_.end(), [](const auto& r) { return r != nullptr; }));
}

void Wiring::FlushRemoteWriters(TimeNs timeout_ns) {
  for (RemoteWriter* w : remote_writer_of_) {
    if (w != nullptr) w->Flush(timeout_ns);
  }
}

nlohmann::json Wiring::ConnectionsSummary() const {
  const Manifest& m = v_.manifest;
  nlohmann::json connections = nlohmann::json::array();
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const auto& decl = m.connections[c];
    if (!channels_[c]) {
      RemoteWriter* w_end = remote_writer_of_[c];
      RemoteReader* r_end = remote_reader_of_[c];
      if (w_end == nullptr && r_end == nullptr) continue;  // between other processes
      const RemoteStats w = w_end ? w_end->stats() : RemoteStats{};
      const RemoteStats r = r_end ? r_end->stats() : RemoteStats{};
      nlohmann::json cj = {{"from", decl.from.ToString()},
                           {"to", decl.to.ToString()},
                           {"transport", "dds"},
                           {"topic", decl.topic},
                           {"end", w_end && r_end ? "both"
                                   : w_end        ? "writer"
                                                  : "reader"},
                           {"policy", decl.policy == Policy::kQueue ? "queue" : "latest"},
                           {"depth", decl.depth},
                           {"delay", 0},
                           {"samples", w.written},
                           {"read", r.read},
                           {"drops", w.write_errors + w.queue_drops + r.write_errors},
                           {"overwritten", r.lost},
                           {"stale_events", r.stale_events}};
      if (r_end) {
        cj["lost"] = r.lost;
        cj["before_first"] = r.before_first;
        cj["rejected"] = r.write_errors;  // beyond the received-sample limits (transport/received_limits.hpp)
        cj["deadline_missed"] = r.deadline_missed;
        cj["peers_lost"] = r.peers_lost;
        cj["matched_writers"] = r.matched;
      }
      if (w_end) {
        cj["matched_readers"] = w.matched;
        cj["queue_drops"] = w.queue_drops;
        cj["queue_slots"] = w.queue_slots;
      }
      connections.push_back(cj);
      continue;
    }
    const ChannelStats s = channels_[c]->stats();
    connections.push_back({{"from", decl.from.ToString()},
                           {"to", decl.to.ToString()},
                           {"policy", decl.policy == Policy::kQueue ? "queue" : "latest"},
                           {"depth", decl.depth},
                           {"delay", decl.delay ? 1 : 0},
                           {"samples", s.written},
                           {"read", s.read},
                           {"drops", s.dropped},
                           {"overwritten", s.overwritten},
                           {"stale_events", s.stale_events}});
  }
  return connections;
}

nlohmann::json Wiring::Ros2Summary() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& e : v_.manifest.ros2) {
    const RemoteWriter* w = ros2_writers_[e.index].get();
    const RemoteReader* r = ros2_readers_[e.index].get();
    if (w == nullptr && r == nullptr) continue;  // in another process
    nlohmann::json j = {{"port", e.port.ToString()}, {"topic", e.RosName()}, {"dds_topic", Ros2DdsTopic(e.RosName())}};
    if (w != nullptr) {
      const RemoteStats s = w->stats();
      j["direction"] = "publish";
      j["written"] = s.written;
      j["write_errors"] = s.write_errors;
      j["queue_drops"] = s.queue_drops;
      j["queue_slots"] = s.queue_slots;
      j["matched_subscribers"] = s.matched;
    } else {
      const RemoteStats s = r->stats();
      j["direction"] = "subscribe";
      j["read"] = s.read;
      j["stale_events"] = s.stale_events;
      j["undecodable"] = s.write_errors;
      j["matched_publishers"] = s.matched;
    }
    list.push_back(std::move(j));
  }
  return list;
}

bool Wiring::RemoteEndsMatched() const {
  for (const auto& w : remote_writers_) {
    if (w->stats().matched == 0) return false;
  }
  for (const auto& r : remote_readers_) {
    if (r->stats().matched == 0) return false;
  }
  return true;
}

}  // namespace rsoi::framework
