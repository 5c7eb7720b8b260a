// Connections over Cyclone DDS: one participant per process, a publisher and a subscriber in
// the deployment's partition, one topic per manifest topic, one writer per (output port, topic)
// and one reader per input. Writes go through a publisher thread (handoff.hpp) unless inline.
#include "transport/dds/dds_transport.hpp"

#include <atomic>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>

#include <dds/dds.h>
#include <spdlog/spdlog.h>

#include "transport/dds/dds_qos.hpp"
#include "transport/dds/wire_types.hpp"
#include "transport/received_limits.hpp"

namespace rsoi::framework {

namespace {

using dds::WireType;

using dds::Apply;
using dds::Qos;
using dds::Reason;

/// Aligned, zeroed storage for one generated struct (null strings and empty sequences).
class WireSample {
 public:
  explicit WireSample(const WireType& t)
      : storage_((t.descriptor->m_size + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t)) {
    // Value-initialised max_align_t elements are copies of one, and a copy leaves the padding
    // between its members as it finds it: zero the bytes themselves.
    std::memset(storage_.data(), 0, storage_.size() * sizeof(std::max_align_t));
  }
  void* get() { return storage_.data(); }

 private:
  std::vector<std::max_align_t> storage_;
};

/// A writer of one topic. Handoff::kThread: Push copies into the ring, the transport's publisher
/// thread converts and writes (Drain); kInline: Push converts and writes.
class DdsWriter final : public RemoteWriter, public Drainable {
 public:
  DdsWriter(dds_entity_t writer, const WireType& type, std::string topic, PublisherThread* publisher)
      : writer_(writer), type_(type), sample_(type), topic_(std::move(topic)), publisher_(publisher) {
    if (publisher_ != nullptr) {
      ring_ = std::make_unique<SampleRing>(*type_.ops, kHandoffSlots);
      publisher_->Add(this);
    }
  }
  ~DdsWriter() override {
    if (publisher_ != nullptr) publisher_->Remove(this);  // writes what is still queued
    dds_delete(writer_);
  }
  DdsWriter(const DdsWriter&) = delete;
  DdsWriter& operator=(const DdsWriter&) = delete;

  void Push(const void* value, TimeNs t) override {
    if (ring_ == nullptr) {
      Write(value);
    } else if (ring_->TryPush(value, t)) {
      publisher_->Wake();
    }
  }

  std::size_t Drain() override {
    std::size_t n = 0;
    TimeNs t = 0;
    while (const void* v = ring_->Front(&t)) {
      Write(v);
      ring_->Release();
      ++n;
    }
    if (const std::uint64_t d = ring_->drops(); d > drops_logged_) {
      if (drops_logged_ == 0)
        spdlog::warn("dds topic '{}': the hand-off queue ({} slots) was full; samples dropped", topic_,
                     ring_->capacity());
      drops_logged_ = d;
    }
    return n;
  }
  bool Idle() const override { return ring_->Empty(); }

  RemoteStats stats() const override {
    RemoteStats s;
    s.written = written_.load();
    s.write_errors = write_errors_.load();
    if (ring_ != nullptr) {
      s.queue_drops = ring_->drops();
      s.queue_slots = static_cast<std::uint32_t>(ring_->capacity());
    }
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer_, &st) == DDS_RETCODE_OK) s.matched = st.current_count;
    return s;
  }

 private:
  void Write(const void* value) {
    type_.ToWire(value, sample_.get(), scratch_);
    const dds_return_t rc = dds_write(writer_, sample_.get());
    if (rc < 0) {
      if (write_errors_.fetch_add(1) == 0) spdlog::warn("dds topic '{}': write failed: {}", topic_, Reason(rc));
    } else {
      written_.fetch_add(1, std::memory_order_relaxed);
    }
  }

  dds_entity_t writer_;
  const WireType& type_;
  WireSample sample_;
  dds::WriteScratch scratch_;
  std::string topic_;
  PublisherThread* publisher_;
  std::unique_ptr<SampleRing> ring_;
  std::uint64_t drops_logged_ = 0;  // the publisher thread's
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> write_errors_{0};
};

class DdsReader final : public RemoteReader {
 public:
  DdsReader(dds_entity_t reader, const WireType& type, std::string topic, bool latest)
      : reader_(reader),
        type_(type),
        wire_(type),
        topic_(std::move(topic)),
        latest_(latest),
        pending_(type.ops->create()) {}
  ~DdsReader() override {
    dds_delete(reader_);
    dds_sample_free(wire_.get(), type_.descriptor, DDS_FREE_CONTENTS);
    type_.ops->destroy(pending_);
  }
  DdsReader(const DdsReader&) = delete;
  DdsReader& operator=(const DdsReader&) = delete;

  void SetClock(const TimeNs* now) override { now_ = now; }

  bool HasUnread() override { return Fetch(); }

  bool Pop(void* dst, rsoi::detail::SampleInfo* info) override {
    if (!Fetch()) return false;
    type_.ops->copy(dst, pending_);
    has_pending_ = false;
    info->write_time = arrival_;
    info->seq = ++seq_;
    read_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }

  const TypeOps& type() const override { return *type_.ops; }
  void NoteStale() override { stale_events_.fetch_add(1, std::memory_order_relaxed); }

  RemoteStats stats() const override {
    RemoteStats s;
    s.read = read_.load();
    s.write_errors = rejected_.load();  // on a reader: samples refused by the received-sample limits
    s.stale_events = stale_events_.load();
    s.peers_lost = peers_lost_.load();
    dds_requested_deadline_missed_status_t dl{};
    if (dds_get_requested_deadline_missed_status(reader_, &dl) == DDS_RETCODE_OK) {
      deadline_missed_ += dl.total_count_change;
    }
    s.deadline_missed = deadline_missed_;
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_, &st) == DDS_RETCODE_OK) s.matched = st.current_count;
    return s;
  }

 private:
  /// Moves the next valid sample (the newest, for `latest`) into pending_; skips the
  /// instance-state notifications DDS delivers when a writer goes away. Takes into wire_, not a
  /// loan: Cyclone frees a loan's strings and sequences when it is returned, and so allocated
  /// them afresh on every take; into our own struct it reuses them (no allocation once warm).
  bool Fetch() {
    PollLiveliness();
    while (!has_pending_ || latest_) {
      void* buf[1] = {wire_.get()};
      dds_sample_info_t si;
      const dds_return_t n = dds_take(reader_, buf, &si, 1, 1);
      if (n <= 0) break;
      if (si.valid_data) {
        type_.FromWire(buf[0], pending_);
        // Within the received-sample limits (an image whose pixels fit its size, a cloud within
        // kMaxCloudPoints with consistent per-point arrays), or dropped and counted.
        if (std::string why = ReceivedSampleProblem(*type_.ops, pending_); !why.empty()) {
          has_pending_ = false;  // pending_ holds the refused sample now
          if (rejected_.fetch_add(1) == 0) spdlog::warn("dds topic '{}': a sample was dropped: {}", topic_, why);
          continue;
        }
        has_pending_ = true;
        arrival_ = now_ ? *now_ : 0;
      }
    }
    return has_pending_;
  }

  void PollLiveliness() {
    dds_liveliness_changed_status_t lc{};
    if (dds_get_liveliness_changed_status(reader_, &lc) != DDS_RETCODE_OK) return;
    if (lc.alive_count == 0 && alive_ > 0) {
      peers_lost_.fetch_add(1);
      spdlog::warn("dds topic '{}': the writer is gone (liveliness lost); the input goes stale", topic_);
    } else if (lc.alive_count > 0 && alive_ == 0 && ever_alive_) {
      spdlog::info("dds topic '{}': a writer is back", topic_);
    }
    ever_alive_ = ever_alive_ || lc.alive_count > 0;
    alive_ = lc.alive_count;
  }

  dds_entity_t reader_;
  const WireType& type_;
  WireSample wire_;  // zeroed; Cyclone grows its strings and sequences as samples need
  std::string topic_;
  const bool latest_;
  void* pending_;
  bool has_pending_ = false;
  TimeNs arrival_ = 0;
  const TimeNs* now_ = nullptr;
  std::uint64_t seq_ = 0;
  std::uint32_t alive_ = 0;
  bool ever_alive_ = false;
  std::atomic<std::uint64_t> read_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> stale_events_{0};
  std::atomic<std::uint64_t> peers_lost_{0};
  mutable std::uint64_t deadline_missed_ = 0;
};

class DdsTransport;

/// Mode requests and reports on two reliable topics of the deployment's partition. Requests are
/// transient-local, so a process that (re)joins late hears the last ones and enters the
/// deployment's current mode.
class DdsModeBus final : public ModeBus {
 public:
  DdsModeBus(std::unique_ptr<RemoteWriter> request_w, std::unique_ptr<RemoteReader> request_r,
             std::unique_ptr<RemoteWriter> report_w, std::unique_ptr<RemoteReader> report_r)
      : request_w_(std::move(request_w)),
        request_r_(std::move(request_r)),
        report_w_(std::move(report_w)),
        report_r_(std::move(report_r)) {
    request_r_->SetClock(&zero_);
    report_r_->SetClock(&zero_);
  }
  void Request(const msg::ModeCommand& command) override { request_w_->Push(&command, 0); }
  void Report(const msg::ModeAck& ack) override { report_w_->Push(&ack, 0); }
  bool TakeRequest(msg::ModeCommand& command) override {
    rsoi::detail::SampleInfo info;
    return request_r_->Pop(&command, &info);
  }
  bool TakeReport(msg::ModeAck& ack) override {
    rsoi::detail::SampleInfo info;
    return report_r_->Pop(&ack, &info);
  }

 private:
  TimeNs zero_ = 0;
  std::unique_ptr<RemoteWriter> request_w_;
  std::unique_ptr<RemoteReader> request_r_;
  std::unique_ptr<RemoteWriter> report_w_;
  std::unique_ptr<RemoteReader> report_r_;
};

class DdsTransport final : public RemoteTransport {
 public:
  DdsTransport(int domain_id, const std::string& partition, Handoff handoff) {
    if (handoff == Handoff::kThread) publisher_thread_ = std::make_unique<PublisherThread>("rsoi-dds-pub");
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain_id), nullptr, nullptr);
    if (participant_ < 0) {
      throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(domain_id) + ": " +
                               Reason(participant_) + " (check CYCLONEDDS_URI)");
    }
    Qos qos;
    dds_qset_partition1(qos.q, partition.c_str());
    publisher_ = dds_create_publisher(participant_, qos.q, nullptr);
    subscriber_ = dds_create_subscriber(participant_, qos.q, nullptr);
    if (publisher_ < 0 || subscriber_ < 0) {
      const dds_return_t rc = publisher_ < 0 ? publisher_ : subscriber_;
      dds_delete(participant_);
      throw std::runtime_error("cannot create the DDS publisher/subscriber of partition '" + partition +
                               "': " + Reason(rc));
    }
  }
  ~DdsTransport() override {
    if (publisher_thread_) publisher_thread_->Stop();
    dds_delete(participant_);
  }
  DdsTransport(const DdsTransport&) = delete;
  DdsTransport& operator=(const DdsTransport&) = delete;

  bool Supports(const std::string& type_name, int type_version) const override {
    return dds::FindWireType(type_name, type_version) != nullptr;
  }

  std::unique_ptr<RemoteWriter> CreateWriter(const std::string& topic, const std::string& type_name, int type_version,
                                             const QosDecl& qos) override {
    const WireType& type = Wire(topic, type_name, type_version);
    Qos q;
    Apply(qos.writer, qos.history, q);
    const dds_entity_t w = dds_create_writer(publisher_, Topic(topic, type), q.q, nullptr);
    if (w < 0) throw std::runtime_error("cannot create a DDS writer on topic '" + topic + "': " + Reason(w));
    return std::make_unique<DdsWriter>(w, type, topic, publisher_thread_.get());
  }

  std::unique_ptr<RemoteReader> CreateReader(const std::string& topic, const std::string& type_name, int type_version,
                                             const QosDecl& qos) override {
    const WireType& type = Wire(topic, type_name, type_version);
    Qos q;
    Apply(qos.reader, qos.history, q);
    const dds_entity_t r = dds_create_reader(subscriber_, Topic(topic, type), q.q, nullptr);
    if (r < 0) throw std::runtime_error("cannot create a DDS reader on topic '" + topic + "': " + Reason(r));
    return std::make_unique<DdsReader>(r, type, topic, qos.history == 1);
  }

  std::unique_ptr<ModeBus> CreateModeBus() override {
    QosDecl requests;
    requests.history = 32;
    requests.writer.durability = requests.reader.durability = Durability::kTransientLocal;
    QosDecl reports;
    reports.history = 64;
    const std::string cmd(msg::ModeCommand::kTypeName);
    const std::string ack(msg::ModeAck::kTypeName);
    return std::make_unique<DdsModeBus>(
        CreateWriter(kRequests, cmd, 1, requests), CreateReader(kRequests, cmd, 1, requests),
        CreateWriter(kReports, ack, 1, reports), CreateReader(kReports, ack, 1, reports));
  }

 private:
  static constexpr const char* kRequests = "rsoi/runtime/mode_request";
  static constexpr const char* kReports = "rsoi/runtime/mode_report";

  const WireType& Wire(const std::string& topic, const std::string& type_name, int version) const {
    const WireType* t = dds::FindWireType(type_name, version);
    if (t == nullptr) {
      throw std::runtime_error("topic '" + topic + "': type " + type_name + "/" + std::to_string(version) +
                               " has no DDS wire format (only the standard messages do)");
    }
    return *t;
  }

  dds_entity_t Topic(const std::string& name, const WireType& type) {
    std::lock_guard<std::mutex> guard(mutex_);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    const dds_entity_t t = dds_create_topic(participant_, type.descriptor, name.c_str(), nullptr, nullptr);
    if (t < 0) throw std::runtime_error("cannot create DDS topic '" + name + "': " + Reason(t));
    topics_.emplace(name, t);
    return t;
  }

  dds_entity_t participant_ = 0;
  dds_entity_t publisher_ = 0;
  dds_entity_t subscriber_ = 0;
  std::mutex mutex_;
  std::map<std::string, dds_entity_t> topics_;
  std::unique_ptr<PublisherThread> publisher_thread_;  // nullptr: Handoff::kInline
};

}  // namespace

std::unique_ptr<RemoteTransport> CreateDdsTransport(int domain_id, const std::string& partition, Handoff handoff) {
  return std::make_unique<DdsTransport>(domain_id, partition, handoff);
}

}  // namespace rsoi::framework
