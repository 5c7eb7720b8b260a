// Connections over Cyclone DDS: one participant per process, a publisher and a subscriber in
// the deployment's partition, one topic per manifest topic, one writer per (output port, topic)
// and one reader per input. Writes go through a publisher thread (handoff.hpp) unless inline.
#include "transport/dds/dds_transport.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <spdlog/spdlog.h>

#include "transport/dds/dds_qos.hpp"
#include "transport/dds/security.hpp"
#include "transport/dds/wire_check.hpp"
#include "transport/dds/wire_types.hpp"
#include "transport/received_limits.hpp"

namespace rsoi::framework {

namespace {

using dds::WireType;

using dds::Apply;
using dds::ArrivalWait;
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
  DdsWriter(dds_entity_t writer, const WireType& type, std::string topic, PublisherThread* publisher, std::size_t slots)
      : writer_(writer), type_(type), sample_(type), topic_(std::move(topic)), publisher_(publisher) {
    if (publisher_ != nullptr) {
      ring_ = std::make_unique<SampleRing>(*type_.ops, slots);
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
    if (dds_get_publication_matched_status(writer_, &st) == DDS_RETCODE_OK) s.matched = st.current_count;
    return s;
  }

 private:
  void Write(const void* value) {
    type_.ToWire(value, sample_.get(), scratch_);
    type_.SetWriterSeq(sample_.get(), ++writer_seq_);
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
  std::uint64_t writer_seq_ = 0;    // the writing thread's: the last sample number written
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
    arrival_wait_.Reset();
    dds_delete(reader_);
    dds_sample_free(wire_.get(), type_.descriptor, DDS_FREE_CONTENTS);
    type_.ops->destroy(pending_);
  }
  DdsReader(const DdsReader&) = delete;
  DdsReader& operator=(const DdsReader&) = delete;

  void SetClock(const TimeNs* now) override { now_ = now; }

  bool HasUnread() override { return Fetch(); }

  bool WaitUnread(TimeNs timeout_ns) override {
    if (Fetch()) return true;
    (void)arrival_wait_.Wait(&reader_, 1, timeout_ns);
    return Fetch();
  }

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
    s.lost = lost_.load();
    s.before_first = before_first_.load();
    dds_requested_deadline_missed_status_t dl{};
    if (dds_get_requested_deadline_missed_status(reader_, &dl) == DDS_RETCODE_OK) {
      deadline_missed_.fetch_add(dl.total_count_change, std::memory_order_relaxed);
    }
    s.deadline_missed = deadline_missed_.load(std::memory_order_relaxed);
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_, &st) == DDS_RETCODE_OK) s.matched = st.current_count;
    return s;
  }

 private:
  /// Moves the next valid sample (the newest, for `latest`) into pending_; skips the
  /// instance-state notifications DDS delivers when a writer goes away. Takes the serialized
  /// sample (dds_takecdr) and checks it with WireSampleProblem before Cyclone deserialises it
  /// (Debian's Cyclone would read past a hostile XCDR2 sample's end: wire_check.hpp). Then
  /// Cyclone deserialises it once, its flat sequences (a cloud's points, an image's pixels)
  /// straight into pending_'s storage and the rest into wire_, not a loan: Cyclone frees a loan's
  /// strings and sequences when it is returned, and so allocated them afresh on every take; into
  /// our own struct it reuses them (no allocation once warm).
  bool Fetch() {
    PollLiveliness();
    while (!has_pending_ || latest_) {
      ddsi_serdata* sd = nullptr;
      dds_sample_info_t si;
      const dds_return_t n = dds_takecdr(reader_, &sd, 1, &si, DDS_ANY_STATE);
      if (n <= 0) break;
      if (!si.valid_data || !Checked(sd)) {
        ddsi_serdata_unref(sd);
        continue;
      }
      if (has_pending_) lost_.fetch_add(1, std::memory_order_relaxed);  // latest: replaced unread
      const bool read = Deserialise(sd);
      ddsi_serdata_unref(sd);
      has_pending_ = false;  // pending_ holds the new sample, or part of it
      if (read) {
        CountGap(si.publication_handle, type_.WriterSeq(wire_.get()));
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

  /// Whether the sample's CDR stays within what arrived (counts_ then says where its sequences
  /// are and how long); otherwise dropped and counted.
  bool Checked(ddsi_serdata* sd) {
    const std::uint32_t size = ddsi_serdata_size(sd);
    ddsrt_iovec_t ref{};
    ddsi_serdata* held = ddsi_serdata_to_ser_ref(sd, 0, size, &ref);
    const char* why = dds::SerializedSampleProblem(type_.descriptor->m_ops,
                                                   static_cast<const unsigned char*>(ref.iov_base), size, &counts_);
    ddsi_serdata_to_ser_unref(held, &ref);
    if (why == nullptr) return true;
    if (rejected_.fetch_add(1) == 0) spdlog::warn("dds topic '{}': a sample was dropped: {}", topic_, why);
    return false;
  }

  /// A checked sample into pending_: its sequences straight into pending_'s own storage, sized
  /// from the check's counts (WireType::PrepareRead), the rest through wire_.
  bool Deserialise(ddsi_serdata* sd) {
    type_.PrepareRead(wire_.get(), pending_, counts_);
    const bool read = ddsi_serdata_to_sample(sd, wire_.get(), nullptr, nullptr);
    if (read) type_.FromPreparedWire(wire_.get(), pending_);
    type_.FinishRead(wire_.get());
    return read;
  }

  /// Counts the samples a writer numbered between its last one taken here and this one. A
  /// writer's first sample sets the start (a late joiner has not lost what came before it).
  void CountGap(dds_instance_handle_t writer, std::uint64_t seq) {
    if (seq == 0) return;  // a writer without sample numbers
    for (auto& [handle, last] : last_seq_) {
      if (handle != writer) continue;
      if (seq > last + 1) lost_.fetch_add(seq - last - 1, std::memory_order_relaxed);
      last = std::max(last, seq);
      return;
    }
    last_seq_.emplace_back(writer, seq);
    before_first_.fetch_add(seq - 1, std::memory_order_relaxed);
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
  WireSample wire_;             // zeroed; Cyclone grows its strings (and sequences not prepared) as samples need
  dds::SequenceCounts counts_;  // of the sample being read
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
  std::atomic<std::uint64_t> lost_{0};
  std::atomic<std::uint64_t> before_first_{0};
  std::vector<std::pair<dds_instance_handle_t, std::uint64_t>> last_seq_;  // per writer: last number taken
  ArrivalWait arrival_wait_;
  mutable std::atomic<std::uint64_t> deadline_missed_{0};  // stats() runs on the arrival group's thread too
};

class DdsTransport;

/// RSOI's Cyclone defaults (cyclonedds_rsoi.xml: fragment size, socket buffers, writer
/// watermarks for large samples), followed by CYCLONEDDS_URI, whose settings win.
std::string DomainConfig() {
  static const char* const kDefaults =
#include "cyclonedds_rsoi.inc"
      ;
  std::string config = kDefaults;
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') config += std::string(",") + uri;
  return config;
}

/// The DDS domains this process made with DomainConfig, shared by its transports on one domain
/// id. A domain made before (by a ROS 2 transport, `rsoi topic`) is used as it is.
class Domains {
 public:
  static void Acquire(int id) {
    std::lock_guard<std::mutex> guard(mutex_);
    Entry& e = entries_[id];
    if (e.users++ > 0) return;
    const std::string config = DomainConfig();
    const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(id), config.c_str());
    e.domain = d > 0 ? d : 0;  // < 0: already there (DDS_RETCODE_PRECONDITION_NOT_MET) or refused;
                               // the participant's creation then reports what is wrong
  }
  /// Deletes a domain this process made once its last transport is gone, unless someone else's
  /// participant still lives in it.
  static void Release(int id) {
    std::lock_guard<std::mutex> guard(mutex_);
    auto it = entries_.find(id);
    if (it == entries_.end() || --it->second.users > 0) return;
    dds_entity_t child = 0;
    if (it->second.domain > 0 && dds_get_children(it->second.domain, &child, 1) == 0) dds_delete(it->second.domain);
    entries_.erase(it);
  }

 private:
  struct Entry {
    dds_entity_t domain = 0;
    int users = 0;
  };
  static inline std::mutex mutex_;
  static inline std::map<int, Entry> entries_;
};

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
  DdsTransport(int domain_id, const std::string& partition, Handoff handoff, const ParticipantSecurity* security)
      : domain_id_(domain_id) {
    if (handoff == Handoff::kThread) publisher_thread_ = std::make_unique<PublisherThread>("rsoi-dds-pub");
    Domains::Acquire(domain_id);
    participant_ = dds::CreateParticipant(domain_id, security);
    if (participant_ < 0) {
      Domains::Release(domain_id);
      throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(domain_id) + ": " +
                               Reason(participant_) + dds::ParticipantHint(security));
    }
    Qos qos;
    dds_qset_partition1(qos.q, partition.c_str());
    publisher_ = dds_create_publisher(participant_, qos.q, nullptr);
    subscriber_ = dds_create_subscriber(participant_, qos.q, nullptr);
    if (publisher_ < 0 || subscriber_ < 0) {
      const dds_return_t rc = publisher_ < 0 ? publisher_ : subscriber_;
      dds_delete(participant_);
      Domains::Release(domain_id);
      throw std::runtime_error("cannot create the DDS publisher/subscriber of partition '" + partition +
                               "': " + Reason(rc));
    }
  }
  ~DdsTransport() override {
    if (publisher_thread_) publisher_thread_->Stop();
    dds_delete(participant_);
    Domains::Release(domain_id_);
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
    // A queue connection's writer rides out a starved publisher thread as long as its queue would
    // (its depth, 64 .. 1024 slots): on a loaded machine 64 ticks at 1 kHz were not enough.
    const std::size_t slots = std::clamp<std::size_t>(qos.history, kHandoffSlots, kMaxHandoffSlots);
    return std::make_unique<DdsWriter>(w, type, topic, publisher_thread_.get(), slots);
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

  int domain_id_;
  dds_entity_t participant_ = 0;
  dds_entity_t publisher_ = 0;
  dds_entity_t subscriber_ = 0;
  std::mutex mutex_;
  std::map<std::string, dds_entity_t> topics_;
  std::unique_ptr<PublisherThread> publisher_thread_;  // nullptr: Handoff::kInline
};

}  // namespace

std::unique_ptr<RemoteTransport> CreateDdsTransport(int domain_id, const std::string& partition, Handoff handoff,
                                                    const ParticipantSecurity* security) {
  return std::make_unique<DdsTransport>(domain_id, partition, handoff, security);
}

}  // namespace rsoi::framework
