// The end-of-run summary: printed, and written to <output_dir>/summary.json.
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "exec/deployment.hpp"

namespace rsoi::framework {

using nlohmann::json;

namespace {
json Percentiles(const LatencyHistogram& h) {
  return {{"count", h.count()},        {"p50", h.Quantile(0.50)}, {"p99", h.Quantile(0.99)},
          {"p999", h.Quantile(0.999)}, {"max", h.max()},          {"mean", h.mean()}};
}
std::string Us(std::uint64_t ns) { return fmt::format("{:.2f}", static_cast<double>(ns) * 1e-3); }
}  // namespace

json Deployment::Summary() const {
  const Manifest& m = v_.manifest;
  json j;
  j["manifest"] = m.file;
  j["name"] = m.name;
  j["clock"] = m.clock == ClockKind::kSim ? "sim" : "real";
  j["seed"] = m.seed;
  j["runtime_s"] = ToSeconds(ran_ns_);
  j["wall_s"] = wall_s_;
  j["exit_code"] = static_cast<int>(exit_code_);
  j["stop_reason"] = stop_reason_;
  j["output_dir"] = output_dir_;
  if (recorder_) j["recording"] = recorder_->Summary();
  if (m.clock == ClockKind::kReal)
    j["realtime_scheduling"] = {{"enabled", realtime_scheduling_}, {"note", realtime_note_}};
  if (m.modes.present) {
    j["mode"] = mode_;
    json changes = json::array();
    for (const auto& r : mode_changes_) {
      changes.push_back({{"at_s", ToSeconds(r.at)},
                         {"from", r.ack.previous_mode},
                         {"to", r.ack.mode},
                         {"request_id", r.ack.request_id},
                         {"success", r.ack.success},
                         {"message", r.ack.message},
                         {"activated", r.ack.activated},
                         {"deactivated", r.ack.deactivated}});
    }
    j["mode_changes"] = changes;
  }
  json groups = json::array();
  for (const auto& g : groups_) {
    json members = json::array();
    for (const auto& member : g.members) members.push_back(member.instance->id());
    json gj = {
        {"rate_hz", g.rate_hz}, {"ticks", g.ticks}, {"deadline_misses", g.deadline_misses}, {"members", members}};
    if (m.clock == ClockKind::kReal) gj["wake_latency_ns"] = Percentiles(g.wake_latency_ns);
    groups.push_back(gj);
  }
  j["rate_groups"] = groups;
  json instances = json::array();
  if (!options_.process.empty()) j["process"] = options_.process;
  if (transport_) {
    j["dds"] = {{"domain_id", options_.domain_id.value_or(m.domain_id)},
                {"partition", options_.partition.value_or(m.partition)}};
  }
  for (std::size_t i = 0; i < instances_.size(); ++i) {
    if (!Local(i)) continue;
    const Instance& inst = *instances_[i];
    const InstanceStats& s = inst.stats();
    const TriggerSpec& t = v_.trigger_of[i];
    const double active_s = ToSeconds(s.active_ns);
    json ij = {{"id", inst.id()},
               {"plugin", inst.plugin_name()},
               {"state", ToString(inst.state())},
               {"trigger", t.kind == TriggerSpec::Kind::kPeriodic ? fmt::format("{} Hz", t.rate_hz) : "on " + t.port},
               {"steps", s.steps},
               {"rate_hz", active_s > 0 ? static_cast<double>(s.steps) / active_s : 0.0},
               {"step_ns", Percentiles(s.step_ns)},
               {"deadline_misses", s.deadline_misses},
               {"errors", s.errors},
               {"safe_states", inst.safe_states()}};
    if (!s.last_error.empty()) ij["last_error"] = s.last_error;
    instances.push_back(ij);
  }
  j["instances"] = instances;
  json connections = json::array();
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const auto& decl = m.connections[c];
    if (!channels_[c]) {
      if (!remote_writer_of_[c] && !remote_reader_of_[c]) continue;  // between other processes
      const RemoteStats w = remote_writer_of_[c] ? remote_writer_of_[c]->stats() : RemoteStats{};
      const RemoteStats r = remote_reader_of_[c] ? remote_reader_of_[c]->stats() : RemoteStats{};
      json cj = {{"from", decl.from.ToString()},
                 {"to", decl.to.ToString()},
                 {"transport", "dds"},
                 {"topic", decl.topic},
                 {"end", remote_writer_of_[c] && remote_reader_of_[c] ? "both"
                         : remote_writer_of_[c]                       ? "writer"
                                                                      : "reader"},
                 {"policy", decl.policy == Policy::kQueue ? "queue" : "latest"},
                 {"depth", decl.depth},
                 {"delay", 0},
                 {"samples", w.written},
                 {"read", r.read},
                 {"drops", w.write_errors},
                 {"overwritten", 0},
                 {"stale_events", r.stale_events}};
      if (remote_reader_of_[c]) {
        cj["deadline_missed"] = r.deadline_missed;
        cj["peers_lost"] = r.peers_lost;
        cj["matched_writers"] = r.matched;
      }
      if (remote_writer_of_[c]) cj["matched_readers"] = w.matched;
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
  j["connections"] = connections;
  if (ros2_) {
    j["ros2"] = {{"domain_id", ros2_domain_}, {"endpoints", Ros2Summary()}};
    if (m.clock == ClockKind::kSim) j["ros2"]["clock_published"] = ros2_->clock_published();
  }
  return j;
}

std::string Deployment::SummaryText() const {
  const json j = Summary();
  std::ostringstream o;
  if (j.contains("process")) o << "process " << j["process"].get<std::string>() << ": ";
  o << fmt::format("{} ({}): {} after {:.3f} s {} time, {:.3f} s wall\n", j["name"].get<std::string>(),
                   j["manifest"].get<std::string>(), j["stop_reason"].get<std::string>(), j["runtime_s"].get<double>(),
                   j["clock"].get<std::string>(), j["wall_s"].get<double>());
  if (j.contains("mode"))
    o << fmt::format("mode: {} ({} change(s))\n", j["mode"].get<std::string>(), j["mode_changes"].size());
  o << fmt::format("{:<20} {:<18} {:<12} {:>10} {:>10} {:>9} {:>9} {:>9} {:>7} {:>6}\n", "instance", "plugin", "state",
                   "rate Hz", "steps", "p50 us", "p99 us", "max us", "misses", "errors");
  for (const auto& i : j["instances"]) {
    o << fmt::format("{:<20} {:<18} {:<12} {:>10.1f} {:>10} {:>9} {:>9} {:>9} {:>7} {:>6}\n",
                     i["id"].get<std::string>(), i["plugin"].get<std::string>(), i["state"].get<std::string>(),
                     i["rate_hz"].get<double>(), i["steps"].get<std::uint64_t>(),
                     Us(i["step_ns"]["p50"].get<std::uint64_t>()), Us(i["step_ns"]["p99"].get<std::uint64_t>()),
                     Us(i["step_ns"]["max"].get<std::uint64_t>()), i["deadline_misses"].get<std::uint64_t>(),
                     i["errors"].get<std::uint64_t>());
    if (i.contains("last_error")) o << "    last error: " << i["last_error"].get<std::string>() << "\n";
  }
  if (!j["connections"].empty()) {
    o << fmt::format("{:<44} {:>10} {:>10} {:>8} {:>11} {:>6}\n", "connection", "samples", "read", "drops",
                     "overwritten", "stale");
    for (const auto& c : j["connections"]) {
      const std::string via = c.contains("topic") ? " [dds " + c["end"].get<std::string>() + "]" : "";
      o << fmt::format("{:<44} {:>10} {:>10} {:>8} {:>11} {:>6}\n",
                       c["from"].get<std::string>() + " -> " + c["to"].get<std::string>() + via,
                       c["samples"].get<std::uint64_t>(), c["read"].get<std::uint64_t>(),
                       c["drops"].get<std::uint64_t>(), c["overwritten"].get<std::uint64_t>(),
                       c["stale_events"].get<std::uint64_t>());
    }
  }
  if (j.contains("ros2")) {
    o << fmt::format("{:<52} {:>10} {:>8} {:>8} {:>6}\n",
                     "ROS 2 endpoint (domain " + std::to_string(j["ros2"]["domain_id"].get<int>()) + ")", "samples",
                     "matched", "errors", "stale");
    for (const auto& e : j["ros2"]["endpoints"]) {
      const bool pub = e["direction"] == "publish";
      o << fmt::format("{:<52} {:>10} {:>8} {:>8} {:>6}\n",
                       e["port"].get<std::string>() + (pub ? " -> " : " <- ") + e["topic"].get<std::string>(),
                       (pub ? e["written"] : e["read"]).get<std::uint64_t>(),
                       (pub ? e["matched_subscribers"] : e["matched_publishers"]).get<std::uint32_t>(),
                       (pub ? e["write_errors"] : e["undecodable"]).get<std::uint64_t>(),
                       pub ? std::uint64_t{0} : e["stale_events"].get<std::uint64_t>());
    }
  }
  if (j.contains("recording")) {
    const json& r = j["recording"];
    o << fmt::format("recording {}: {} messages on {} streams, {} dropped, {:.1f} MB encoded -> {:.1f} MB ({})\n",
                     r["file"].get<std::string>(), r["recorded"].get<std::uint64_t>(), r["streams"].size(),
                     r["dropped"].get<std::uint64_t>(), static_cast<double>(r["bytes"].get<std::uint64_t>()) / 1e6,
                     static_cast<double>(r["file_bytes"].get<std::uint64_t>()) / 1e6,
                     r["compression"].get<std::string>());
    if (r.contains("error")) o << "    recording error: " << r["error"].get<std::string>() << "\n";
  }
  return o.str();
}

void Deployment::WriteSummary() const {
  const std::string path = output_dir_ + "/summary.json";
  std::ofstream out(path);
  if (!out) {
    spdlog::error("cannot write {}", path);
    return;
  }
  out << Summary().dump(2) << "\n";
}

}  // namespace rsoi::framework
