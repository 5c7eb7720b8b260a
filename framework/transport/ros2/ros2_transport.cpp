// ROS 2 endpoints over Cyclone DDS with raw-CDR topics (raw_cdr.hpp) and the ROS 2 mapping.
#include "transport/ros2/ros2_transport.hpp"

#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <vector>

#include <dds/dds.h>
#include <spdlog/spdlog.h>

#include "rsoi/msg/inspect.hpp"
#include "rsoi/ros2/mapping.hpp"
#include "rsoi/type.hpp"
#include "transport/dds/dds_qos.hpp"
#include "transport/dds/security.hpp"
#include "transport/received_limits.hpp"
#include "transport/ros2/raw_cdr.hpp"

namespace rsoi::framework {

namespace {

using ros2dds::Bytes;

using dds::Qos;
using dds::Reason;

/// ROS 2's QoS as rmw_cyclonedds sets it (create_readwrite_qos): the end's policies, keep-last,
/// autodispose off, XCDR1.
void ApplyRos2(const QosEnd& e, std::size_t history, Qos& qos) {
  dds::Apply(e, history, qos);
  dds_qset_writer_data_lifecycle(qos.q, false);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos.q, 1, &xcdr1);
}

const ros2::Mapping& MappingOf(const std::string& topic, const std::string& type_name, int version) {
  const ros2::Mapping* m = ros2::FindMapping(type_name, version);
  if (m == nullptr) {
    throw std::runtime_error("ROS 2 topic '" + topic + "': " + type_name + "/" + std::to_string(version) +
                             " has no ROS 2 mapping");
  }
  return *m;
}

/// The shared /clock publisher of a sim-clock deployment.
struct ClockPublisher {
  dds_entity_t writer = 0;
  const ddsi_sertype* type = nullptr;
  std::atomic<TimeNs> last{-1};
  std::atomic<std::uint64_t> published{0};
  std::vector<std::uint8_t> buf;

  void Advance(TimeNs t) {
    if (writer <= 0) return;
    TimeNs seen = last.load(std::memory_order_relaxed);
    if (t <= seen || !last.compare_exchange_strong(seen, t)) return;
    // Only under the sim clock, whose rate groups all step on one thread (or, with a publisher
    // thread, on that thread): buf has one user.
    ros2::CdrWriter w(buf);
    w.Start();
    const ros2::RosTime rt = ros2::ToRosTime(t);
    w.Put<std::int32_t>(rt.sec);
    w.Put<std::uint32_t>(rt.nanosec);
    ros2dds::RawSerdata* sd = ros2dds::MakeSerdata(type, buf.data(), buf.size());
    ros2dds::HandOver(sd);
    if (dds_writecdr(writer, sd) >= 0) published.fetch_add(1);
  }
};

/// A writer of one ROS 2 topic (a DDS writer per part). Handoff::kThread: Push copies the value
/// into the ring and the transport's publisher thread encodes and writes it (Drain); kInline:
/// Push encodes and writes.
class Ros2Writer final : public RemoteWriter, public Drainable {
 public:
  struct Part {
    dds_entity_t writer;
    const ddsi_sertype* type;
    std::string topic;
  };
  Ros2Writer(const ros2::Mapping& mapping, const TypeOps& ops, std::vector<Part> parts,
             const std::atomic<std::int64_t>& offset, ClockPublisher* clock, PublisherThread* publisher)
      : mapping_(mapping), parts_(std::move(parts)), offset_(offset), clock_(clock), publisher_(publisher) {
    if (publisher_ != nullptr) {
      ring_ = std::make_unique<SampleRing>(ops, kHandoffSlots);
      publisher_->Add(this);
    }
  }
  ~Ros2Writer() override {
    if (publisher_ != nullptr) publisher_->Remove(this);  // writes what is still queued
    for (auto& p : parts_) dds_delete(p.writer);
  }
  Ros2Writer(const Ros2Writer&) = delete;
  Ros2Writer& operator=(const Ros2Writer&) = delete;

  void Push(const void* value, TimeNs t) override {
    if (ring_ == nullptr) {
      Write(value, t);
    } else if (ring_->TryPush(value, t)) {
      publisher_->Wake();
    }
  }

  std::size_t Drain() override {
    std::size_t n = 0;
    TimeNs t = 0;
    while (const void* v = ring_->Front(&t)) {
      Write(v, t);
      ring_->Release();
      ++n;
    }
    if (const std::uint64_t d = ring_->drops(); d > drops_logged_) {
      if (drops_logged_ == 0)
        spdlog::warn("ROS 2 topic '{}': the hand-off queue ({} slots) was full; samples dropped", parts_[0].topic,
                     ring_->capacity());
      drops_logged_ = d;
    }
    return n;
  }
  bool Idle() const override { return ring_->Empty(); }
  void Flush(TimeNs timeout_ns) override {
    if (ring_ != nullptr) WaitDrained(*ring_, timeout_ns);
  }

  RemoteStats stats() const override {
    RemoteStats s;
    s.written = written_.load();
    s.write_errors = write_errors_.load();
    if (ring_ != nullptr) {
      s.queue_drops = ring_->drops();
      s.queue_slots = static_cast<std::uint32_t>(ring_->capacity());
    }
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(parts_[0].writer, &st) == DDS_RETCODE_OK) s.matched = st.current_count;
    return s;
  }

 private:
  void Write(const void* value, TimeNs t) {
    if (clock_ != nullptr) clock_->Advance(t);
    const std::int64_t offset = offset_.load(std::memory_order_relaxed);
    for (std::size_t i = 0; i < parts_.size(); ++i) {
      ros2::CdrWriter w(buf_);
      mapping_.encode(value, i, offset, w);
      ros2dds::RawSerdata* sd = ros2dds::MakeSerdata(parts_[i].type, buf_.data(), buf_.size());
      ros2dds::HandOver(sd);
      const dds_return_t rc = dds_writecdr(parts_[i].writer, sd);
      if (rc < 0) {
        if (write_errors_.fetch_add(1) == 0)
          spdlog::warn("ROS 2 topic '{}': write failed: {}", parts_[i].topic, Reason(rc));
        return;
      }
    }
    written_.fetch_add(1, std::memory_order_relaxed);
  }

  const ros2::Mapping& mapping_;
  std::vector<Part> parts_;
  const std::atomic<std::int64_t>& offset_;
  ClockPublisher* clock_;
  PublisherThread* publisher_;
  std::unique_ptr<SampleRing> ring_;
  std::uint64_t drops_logged_ = 0;  // the publisher thread's
  std::vector<std::uint8_t> buf_;   // the writing thread's
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> write_errors_{0};
};

class Ros2Reader final : public RemoteReader {
 public:
  Ros2Reader(const ros2::Mapping& mapping, const TypeOps& ops, std::vector<dds_entity_t> readers, std::string topic,
             const std::atomic<std::int64_t>& offset)
      : mapping_(mapping),
        ops_(ops),
        readers_(std::move(readers)),
        topic_(std::move(topic)),
        offset_(offset),
        pending_(ops.create()),
        seen_(readers_.size(), false) {}
  ~Ros2Reader() override {
    arrival_wait_.Reset();
    for (dds_entity_t r : readers_) dds_delete(r);
    ops_.destroy(pending_);
  }

  void SetClock(const TimeNs* now) override { now_ = now; }
  bool HasUnread() override { return Fetch(); }

  bool WaitUnread(TimeNs timeout_ns) override {
    if (Fetch()) return true;
    (void)arrival_wait_.Wait(readers_.data(), readers_.size(), timeout_ns);
    return Fetch();
  }

  bool Pop(void* dst, rsoi::detail::SampleInfo* info) override {
    if (!Fetch()) return false;
    ops_.copy(dst, pending_);
    has_pending_ = false;
    info->write_time = arrival_;
    info->seq = ++seq_;
    read_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }

  const TypeOps& type() const override { return ops_; }
  void NoteStale() override { stale_events_.fetch_add(1, std::memory_order_relaxed); }

  RemoteStats stats() const override {
    RemoteStats s;
    s.read = read_.load();
    s.stale_events = stale_events_.load();
    s.write_errors = decode_errors_.load();  // on a reader: samples that did not decode
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(readers_[0], &st) == DDS_RETCODE_OK) s.matched = st.current_count;
    return s;
  }

 private:
  /// Takes what arrived on every part; a value is complete when part 0 arrives after every other
  /// part has been heard once (a stereo pair's right image before its left one).
  bool Fetch() {
    const std::int64_t offset = offset_.load(std::memory_order_relaxed);
    for (std::size_t i = readers_.size(); i-- > 0;) {
      for (;;) {
        ddsi_serdata* sd = nullptr;
        dds_sample_info_t si;
        const dds_return_t n = dds_takecdr(readers_[i], &sd, 1, &si, DDS_ANY_STATE);
        if (n <= 0) break;
        ros2dds::TakeOver(sd);
        if (si.valid_data) {
          const auto bytes = Bytes(sd);
          try {
            ros2::CdrReader r(bytes.data(), bytes.size());
            mapping_.decode(r, i, offset, pending_);
            seen_[i] = true;
            if (i == 0 && Complete()) {
              // Decoded but beyond the received-sample limits (an image whose pixels do not fit
              // its size, a cloud of 1e9 points): dropped like a sample that does not decode.
              if (std::string why = ReceivedSampleProblem(ops_, pending_); !why.empty()) throw std::runtime_error(why);
              has_pending_ = true;
              arrival_ = now_ ? *now_ : 0;
            }
          } catch (const std::exception& e) {
            // pending_ holds what the bad sample overwrote: not delivered, whatever came before.
            has_pending_ = false;
            if (decode_errors_.fetch_add(1) == 0) {
              spdlog::warn("ROS 2 topic '{}': a sample that does not decode as {} was dropped: {}", topic_,
                           mapping_.parts[i].type, e.what());
            }
          }
        }
        ddsi_serdata_unref(sd);
      }
    }
    return has_pending_;
  }

  bool Complete() const {
    for (bool s : seen_) {
      if (!s) return false;
    }
    return true;
  }

  const ros2::Mapping& mapping_;
  const TypeOps& ops_;
  std::vector<dds_entity_t> readers_;
  std::string topic_;
  const std::atomic<std::int64_t>& offset_;
  void* pending_;
  std::vector<bool> seen_;
  bool has_pending_ = false;
  TimeNs arrival_ = 0;
  const TimeNs* now_ = nullptr;
  std::uint64_t seq_ = 0;
  std::atomic<std::uint64_t> read_{0};
  std::atomic<std::uint64_t> stale_events_{0};
  std::atomic<std::uint64_t> decode_errors_{0};
  dds::ArrivalWait arrival_wait_;
};

class Ros2TransportImpl final : public Ros2Transport {
 public:
  Ros2TransportImpl(int domain_id, bool publish_clock, Handoff handoff, const ParticipantSecurity* security) {
    if (handoff == Handoff::kThread) publisher_thread_ = std::make_unique<PublisherThread>("rsoi-ros2-pub");
    participant_ = dds::CreateParticipant(domain_id, security);
    if (participant_ < 0) {
      throw std::runtime_error("cannot create a DDS participant for ROS 2 on domain " + std::to_string(domain_id) +
                               ": " + Reason(participant_) + dds::ParticipantHint(security));
    }
    // ROS 2 uses the default partition: publisher and subscriber with no QoS.
    publisher_ = dds_create_publisher(participant_, nullptr, nullptr);
    subscriber_ = dds_create_subscriber(participant_, nullptr, nullptr);
    if (publish_clock) {
      QosDecl q;
      Qos qos;
      ApplyRos2(q.writer, 1, qos);
      clock_.type = nullptr;
      const dds_entity_t topic = Topic("rt/clock", "rosgraph_msgs::msg::dds_::Clock_");
      clock_.writer = dds_create_writer(publisher_, topic, qos.q, nullptr);
      if (clock_.writer < 0) throw std::runtime_error("cannot create the /clock writer: " + Reason(clock_.writer));
      clock_.type = Sertype(clock_.writer);
    }
  }
  ~Ros2TransportImpl() override {
    if (publisher_thread_) publisher_thread_->Stop();
    dds_delete(participant_);
  }
  Ros2TransportImpl(const Ros2TransportImpl&) = delete;
  Ros2TransportImpl& operator=(const Ros2TransportImpl&) = delete;

  void SetTimeOffset(std::int64_t offset_ns) override { offset_.store(offset_ns); }
  std::uint64_t clock_published() const override { return clock_.published.load(); }

  bool Supports(const std::string& type_name, int type_version) const override {
    return ros2::FindMapping(type_name, type_version) != nullptr;
  }

  std::unique_ptr<RemoteWriter> CreateWriter(const std::string& topic, const std::string& type_name, int type_version,
                                             const QosDecl& qos) override {
    const ros2::Mapping& m = MappingOf(topic, type_name, type_version);
    const TypeOps* ops = msg::StandardTypeOps(type_name + "/" + std::to_string(type_version));
    if (ops == nullptr)
      throw std::runtime_error("ROS 2 topic '" + topic + "': " + type_name + " is not a standard type");
    Qos q;
    ApplyRos2(qos.writer, qos.history, q);
    std::vector<Ros2Writer::Part> parts;
    for (const auto& part : m.parts) {
      const std::string name = Ros2DdsTopic(topic + std::string(part.suffix));
      const dds_entity_t w = dds_create_writer(publisher_, Topic(name, ros2::DdsTypeName(part.type)), q.q, nullptr);
      if (w < 0) throw std::runtime_error("cannot create a DDS writer on ROS 2 topic '" + topic + "': " + Reason(w));
      parts.push_back({w, Sertype(w), topic + std::string(part.suffix)});
    }
    return std::make_unique<Ros2Writer>(m, *ops, std::move(parts), offset_, clock_.writer > 0 ? &clock_ : nullptr,
                                        publisher_thread_.get());
  }

  std::unique_ptr<RemoteReader> CreateReader(const std::string& topic, const std::string& type_name, int type_version,
                                             const QosDecl& qos) override {
    const ros2::Mapping& m = MappingOf(topic, type_name, type_version);
    const TypeOps* ops = msg::StandardTypeOps(type_name + "/" + std::to_string(type_version));
    if (ops == nullptr)
      throw std::runtime_error("ROS 2 topic '" + topic + "': " + type_name + " is not a standard type");
    Qos q;
    ApplyRos2(qos.reader, qos.history, q);
    std::vector<dds_entity_t> readers;
    for (const auto& part : m.parts) {
      const std::string name = Ros2DdsTopic(topic + std::string(part.suffix));
      const dds_entity_t r = dds_create_reader(subscriber_, Topic(name, ros2::DdsTypeName(part.type)), q.q, nullptr);
      if (r < 0) throw std::runtime_error("cannot create a DDS reader on ROS 2 topic '" + topic + "': " + Reason(r));
      readers.push_back(r);
    }
    return std::make_unique<Ros2Reader>(m, *ops, std::move(readers), topic, offset_);
  }

  std::unique_ptr<ModeBus> CreateModeBus() override {
    throw std::logic_error("ROS 2 endpoints carry no mode bus (modes travel on RSOI's own DDS topics)");
  }

 private:
  /// The sertype a writer's topic uses (the one Cyclone interned).
  const ddsi_sertype* Sertype(dds_entity_t writer) {
    std::lock_guard<std::mutex> guard(mutex_);
    const dds_entity_t topic = dds_get_topic(writer);
    auto it = sertypes_.find(topic);
    return it == sertypes_.end() ? nullptr : it->second;
  }

  dds_entity_t Topic(const std::string& name, const std::string& dds_type) {
    std::lock_guard<std::mutex> guard(mutex_);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    ddsi_sertype* st = ros2dds::CreateRawSertype(dds_type);
    ddsi_sertype* given = st;
    const dds_entity_t t = dds_create_topic_sertype(participant_, name.c_str(), &st, nullptr, nullptr, nullptr);
    if (t < 0) {
      ddsi_sertype_free(given);
      throw std::runtime_error("cannot create DDS topic '" + name + "' (" + dds_type + "): " + Reason(t));
    }
    topics_.emplace(name, t);
    sertypes_[t] = st;
    return t;
  }

  dds_entity_t participant_ = 0;
  dds_entity_t publisher_ = 0;
  dds_entity_t subscriber_ = 0;
  std::atomic<std::int64_t> offset_{0};
  ClockPublisher clock_;
  std::mutex mutex_;
  std::map<std::string, dds_entity_t> topics_;
  std::map<dds_entity_t, const ddsi_sertype*> sertypes_;
  std::unique_ptr<PublisherThread> publisher_thread_;  // nullptr: Handoff::kInline
};

}  // namespace

std::string Ros2DdsTopic(const std::string& ros_name) {
  return "rt" + (ros_name.empty() || ros_name[0] != '/' ? "/" + ros_name : ros_name);
}

std::unique_ptr<Ros2Transport> CreateRos2Transport(int domain_id, bool publish_clock, Handoff handoff,
                                                   const ParticipantSecurity* security) {
  return std::make_unique<Ros2TransportImpl>(domain_id, publish_clock, handoff, security);
}

}  // namespace rsoi::framework
