// Topic discovery and raw subscriptions for `rsoi topic` (topic_tools.hpp).
#include "transport/ros2/topic_tools.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <stdexcept>
#include <thread>

#include <dds/dds.h>

#include "transport/dds/dds_qos.hpp"
#include "transport/ros2/raw_cdr.hpp"

namespace rsoi::framework {

namespace {

using dds::Reason;

class Participant {
 public:
  Participant(int domain, const ParticipantSecurity* security) : pp_(dds::CreateParticipant(domain, security)) {
    if (pp_ < 0) {
      throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(domain) + ": " +
                               Reason(pp_) + dds::ParticipantHint(security));
    }
  }
  ~Participant() { dds_delete(pp_); }
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  dds_entity_t get() const { return pp_; }

 private:
  dds_entity_t pp_;
};

bool Hidden(const std::string& topic) {
  return topic.rfind("DCPS", 0) == 0 || topic.rfind("rsoi/runtime/", 0) == 0 || topic == "ros_discovery_info" ||
         topic.rfind("rq/", 0) == 0 || topic.rfind("rr/", 0) == 0;
}

/// Reads every endpoint sample of a builtin topic into the table.
void Collect(dds_entity_t reader, bool publication, std::map<std::string, DiscoveredTopic>& out) {
  void* buf[64] = {};
  dds_sample_info_t si[64];
  for (;;) {
    const dds_return_t n = dds_take(reader, buf, si, 64, 64);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!si[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(buf[i]);
      const std::string topic = e->topic_name ? e->topic_name : "";
      if (topic.empty() || Hidden(topic)) continue;
      DiscoveredTopic& t = out[topic];
      t.dds_topic = topic;
      t.dds_type = e->type_name ? e->type_name : "";
      t.type = DemangleType(t.dds_type);
      const std::string ros = DemangleRos2Topic(topic);
      t.ros2 = !ros.empty() && t.dds_type.find("::msg::dds_::") != std::string::npos;
      t.name = t.ros2 ? ros : topic;
      (publication ? t.publishers : t.subscribers) += 1;
      if (publication) {
        dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
        const bool tl = e->qos != nullptr && dds_qget_durability(e->qos, &durability) &&
                        durability >= DDS_DURABILITY_TRANSIENT_LOCAL;
        t.latched = (t.publishers == 1 || t.latched) && tl;
        uint32_t np = 0;
        char** ps = nullptr;
        if (e->qos != nullptr && dds_qget_partition(e->qos, &np, &ps)) {
          for (uint32_t k = 0; k < np; ++k) {
            const std::string p = ps[k];
            if (std::find(t.partitions.begin(), t.partitions.end(), p) == t.partitions.end()) t.partitions.push_back(p);
            dds_free(ps[k]);
          }
          dds_free(ps);
        }
      }
    }
    dds_return_loan(reader, buf, n);
  }
}

class RawReaderImpl final : public RawTopicReader {
 public:
  RawReaderImpl(int domain, const DiscoveredTopic& t, std::size_t depth, const ParticipantSecurity* security)
      : pp_(domain, security) {
    // Under DDS Security a topic or reader the permissions do not grant is refused here.
    const std::string granted =
        security == nullptr ? "" : " (" + security->permissions + " must grant its subscription)";
    const dds_entity_t topic = ros2dds::CreateRawTopic(pp_.get(), t.dds_topic, t.dds_type, /*xcdr2=*/true);
    if (topic < 0) throw std::runtime_error("cannot subscribe to '" + t.dds_topic + "': " + Reason(topic) + granted);
    dds_qos_t* q = dds_create_qos();
    if (!t.partitions.empty()) {
      std::vector<const char*> names;
      for (const auto& p : t.partitions) names.push_back(p.c_str());
      dds_qset_partition(q, static_cast<uint32_t>(names.size()), names.data());
    }
    const dds_entity_t sub = dds_create_subscriber(pp_.get(), q, nullptr);
    dds_delete_qos(q);
    q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, static_cast<int32_t>(depth));
    if (t.latched) dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    const dds_data_representation_id_t reps[2] = {DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2};
    dds_qset_data_representation(q, 2, reps);
    reader_ = dds_create_reader(sub, topic, q, nullptr);
    dds_delete_qos(q);
    if (reader_ < 0)
      throw std::runtime_error("cannot subscribe to '" + t.dds_topic + "': " + Reason(reader_) + granted);
    waitset_ = dds_create_waitset(pp_.get());
    const dds_entity_t cond = dds_create_readcondition(reader_, DDS_ANY_STATE);
    dds_waitset_attach(waitset_, cond, 0);
  }

  bool Next(std::vector<std::uint8_t>& bytes, double timeout_s) override {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      ddsi_serdata* sd = nullptr;
      dds_sample_info_t si;
      while (dds_takecdr(reader_, &sd, 1, &si, DDS_ANY_STATE) > 0) {
        const bool valid = si.valid_data;
        if (valid) {
          const auto b = ros2dds::Bytes(sd);
          bytes.assign(b.begin(), b.end());
        }
        ddsi_serdata_unref(sd);
        if (valid) return true;
      }
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::steady_clock::duration::zero()) return false;
      dds_waitset_wait(waitset_, nullptr, 0, std::chrono::duration_cast<std::chrono::nanoseconds>(left).count());
    }
  }

  int matched() const override {
    dds_subscription_matched_status_t st{};
    return dds_get_subscription_matched_status(reader_, &st) == DDS_RETCODE_OK ? static_cast<int>(st.current_count) : 0;
  }

 private:
  Participant pp_;
  dds_entity_t reader_ = 0;
  dds_entity_t waitset_ = 0;
};

}  // namespace

std::string DemangleRos2Topic(const std::string& dds_topic) {
  if (dds_topic.rfind("rt/", 0) != 0) return "";
  return dds_topic.substr(2);
}

std::string DemangleType(const std::string& dds_type) {
  const std::string marker = "::msg::dds_::";
  if (const auto at = dds_type.find(marker); at != std::string::npos && dds_type.back() == '_') {
    std::string pkg = dds_type.substr(0, at);
    for (std::size_t p; (p = pkg.find("::")) != std::string::npos;) pkg.replace(p, 2, "/");
    return pkg + "/msg/" + dds_type.substr(at + marker.size(), dds_type.size() - at - marker.size() - 1);
  }
  if (dds_type.rfind("rsoi::dds::", 0) == 0) return "rsoi.msg." + dds_type.substr(11) + "/1";
  return dds_type;
}

std::vector<DiscoveredTopic> DiscoverTopics(int domain_id, double wait_s, const ParticipantSecurity* security) {
  Participant pp(domain_id, security);
  const dds_entity_t pubs = dds_create_reader(pp.get(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  const dds_entity_t subs = dds_create_reader(pp.get(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  if (pubs < 0 || subs < 0)
    throw std::runtime_error("cannot read the DDS builtin topics: " + Reason(pubs < 0 ? pubs : subs));
  std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
  std::map<std::string, DiscoveredTopic> found;
  Collect(pubs, true, found);
  Collect(subs, false, found);
  std::vector<DiscoveredTopic> list;
  list.reserve(found.size());
  for (auto& [name, t] : found) list.push_back(std::move(t));
  std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return list;
}

std::unique_ptr<RawTopicReader> CreateRawTopicReader(int domain_id, const DiscoveredTopic& topic, std::size_t depth,
                                                     const ParticipantSecurity* security) {
  return std::make_unique<RawReaderImpl>(domain_id, topic, depth, security);
}

}  // namespace rsoi::framework
