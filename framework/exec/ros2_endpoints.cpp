// The manifest's `ros2` section at run time: each local port entry gets a ROS 2 writer (output) or
// reader (input) from one ROS 2 transport, attached like a remote connection's end.
#include <algorithm>
#include <cstdlib>

#include <spdlog/spdlog.h>

#include "common/text.hpp"
#include "exec/deployment.hpp"

namespace rsoi::framework {

using rsoi::detail::PortAccess;

namespace {

/// --domain-id, else the manifest's domain_id, else ROS_DOMAIN_ID, else 0 (ROS 2's default).
int Ros2Domain(const Manifest& m, const RunOptions& o) {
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

}  // namespace

void Deployment::WireRos2() {
  const Manifest& m = v_.manifest;
  ros2_writers_.resize(m.ros2.size());
  ros2_readers_.resize(m.ros2.size());
  bool any = false;
  for (const auto& e : m.ros2) {
    const InstanceDecl* d = m.FindInstance(e.port.instance);
    any = any || (d != nullptr && Local(d->index));
  }
  if (!any) return;
  const int domain = ros2_domain_ = Ros2Domain(m, options_);
  try {
    ros2_ = CreateRos2Transport(domain, m.clock == ClockKind::kSim);
  } catch (const std::exception& e) {
    throw SetupError(Error(m.file, "/ros2", e.what()));
  }
  for (const auto& e : m.ros2) {
    const InstanceDecl* d = m.FindInstance(e.port.instance);
    if (d == nullptr || !Local(d->index)) continue;
    const PortInfo* info = v_.plugin_of[d->index]->FindPort(e.port.port);
    const auto slash = info->type.rfind('/');
    const std::string type_name = info->type.substr(0, slash);
    const int version = std::stoi(info->type.substr(slash + 1));
    PortBase* port = FindInstance(e.port.instance)->component().FindPort(e.port.port);
    try {
      if (info->direction == PortDirection::kOutput) {
        auto w = ros2_->CreateWriter(e.RosName(), type_name, version, e.qos);
        PortAccess::AddWriter(*dynamic_cast<OutputPortBase*>(port), w.get());
        ros2_writers_[e.index] = std::move(w);
      } else {
        auto r = ros2_->CreateReader(e.RosName(), type_name, version, e.qos);
        // Staleness: the entry's max_age, else the deadline it requests, else its lease.
        const double max_age = e.max_age_s > 0               ? e.max_age_s
                               : e.qos.reader.deadline_s > 0 ? e.qos.reader.deadline_s
                                                             : e.qos.reader.liveliness_lease_s;
        PortAccess::BindReader(*dynamic_cast<InputPortBase*>(port), r.get(), max_age > 0 ? FromSeconds(max_age) : 0);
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

nlohmann::json Deployment::Ros2Summary() const {
  nlohmann::json list = nlohmann::json::array();
  const Manifest& m = v_.manifest;
  for (const auto& e : m.ros2) {
    const RemoteWriter* w = ros2_writers_.empty() ? nullptr : ros2_writers_[e.index].get();
    const RemoteReader* r = ros2_readers_.empty() ? nullptr : ros2_readers_[e.index].get();
    if (w == nullptr && r == nullptr) continue;  // in another process
    nlohmann::json j = {{"port", e.port.ToString()}, {"topic", e.RosName()}, {"dds_topic", Ros2DdsTopic(e.RosName())}};
    if (w != nullptr) {
      const RemoteStats s = w->stats();
      j["direction"] = "publish";
      j["written"] = s.written;
      j["write_errors"] = s.write_errors;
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

}  // namespace rsoi::framework
