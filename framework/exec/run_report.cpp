#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "exec/run_report.hpp"

namespace rsoi::framework {

using nlohmann::json;

json LatencySummary(const LatencyHistogram& h) {
  return {{"count", h.count()},        {"p50", h.Quantile(0.50)}, {"p99", h.Quantile(0.99)},
          {"p999", h.Quantile(0.999)}, {"max", h.max()},          {"mean", h.mean()}};
}

namespace {
std::string Us(std::uint64_t ns) { return fmt::format("{:.2f}", static_cast<double>(ns) * 1e-3); }
}  // namespace

json InstancesSummary(const ValidatedDeployment& v, const LocalInstances& local, bool live) {
  json instances = json::array();
  for (const auto& inst : local.list()) {
    const InstanceStats& s = inst->stats();
    const TriggerSpec& t = v.trigger_of[inst->index()];
    const double active_s = ToSeconds(s.active_ns);
    json ij = {{"id", inst->id()},
               {"plugin", inst->plugin_name()},
               {"state", ToString(inst->state())},
               {"trigger", t.kind == TriggerSpec::Kind::kPeriodic ? fmt::format("{} Hz", t.rate_hz) : "on " + t.port},
               {"steps", s.steps.get()},
               {"rate_hz", active_s > 0 && !live ? static_cast<double>(s.steps) / active_s : 0.0},
               {"step_ns", LatencySummary(s.step_ns)},
               {"deadline_misses", s.deadline_misses.get()},
               {"errors", s.errors.get()},
               {"safe_states", inst->safe_states()}};
    if (!live && !s.last_error.empty()) ij["last_error"] = s.last_error;
    instances.push_back(ij);
  }
  return instances;
}

std::string SummaryText(const json& j) {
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
    o << fmt::format("{:<52} {:>10} {:>8} {:>8} {:>8} {:>6}\n",
                     "ROS 2 endpoint (domain " + std::to_string(j["ros2"]["domain_id"].get<int>()) + ")", "samples",
                     "matched", "errors", "dropped", "stale");
    for (const auto& e : j["ros2"]["endpoints"]) {
      const bool pub = e["direction"] == "publish";
      o << fmt::format("{:<52} {:>10} {:>8} {:>8} {:>8} {:>6}\n",
                       e["port"].get<std::string>() + (pub ? " -> " : " <- ") + e["topic"].get<std::string>(),
                       (pub ? e["written"] : e["read"]).get<std::uint64_t>(),
                       (pub ? e["matched_subscribers"] : e["matched_publishers"]).get<std::uint32_t>(),
                       (pub ? e["write_errors"] : e["undecodable"]).get<std::uint64_t>(),
                       pub ? e["queue_drops"].get<std::uint64_t>() : std::uint64_t{0},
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

bool WriteSummary(const json& summary, const std::string& output_dir) {
  const std::string path = output_dir + "/summary.json";
  std::ofstream out(path);
  if (out << summary.dump(2) << "\n") return true;
  spdlog::error("cannot write {}", path);
  return false;
}

}  // namespace rsoi::framework
