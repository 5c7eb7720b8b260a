#include "record/recorder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

#include <fmt/ranges.h>

#include "rsoi/msg/text.hpp"

namespace rsoi::framework {

namespace {

// rosbag2's YAML for one offered QoS (reliable, volatile, keep-last 10; every duration infinite):
// what `ros2 bag play` offers again when it republishes the channel.
constexpr const char* kOfferedQos =
    "- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n"
    "  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n"
    "  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n"
    "  liveliness: 1\n  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n"
    "  avoid_ros_namespace_conventions: false\n";

}  // namespace

std::string RosTopicName(std::string_view instance, std::string_view port) {
  std::string out = "/";
  auto add = [&out](std::string_view token) {
    for (std::size_t i = 0; i < token.size(); ++i) {
      const char c = token[i];
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || (c >= '0' && c <= '9' && i > 0);
      out += ok ? c : '_';
    }
  };
  add(instance);
  out += '/';
  add(port);
  return out;
}

/// One recorded output port: a bounded SPSC ring of values made once, at AddStream.
class Recorder::Tap final : public rsoi::detail::ChannelWriter {
 public:
  Tap(std::string topic, const TypeOps& type, const ros2::Mapping* mapping, std::size_t depth, bool lossless,
      const std::atomic<bool>& give_up)
      : topic_(std::move(topic)), type_(type), mapping_(mapping), lossless_(lossless), give_up_(give_up) {
    slots_.resize(depth < 2 ? 2 : depth);
    times_.resize(slots_.size());
    for (auto& s : slots_) s = type_.create();
  }
  ~Tap() override {
    for (void* s : slots_) type_.destroy(s);
  }
  Tap(const Tap&) = delete;
  Tap& operator=(const Tap&) = delete;

  // The producer: the port's rate-group thread.
  void Push(const void* value, TimeNs now) override {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    while (tail - head_.load(std::memory_order_acquire) >= slots_.size()) {
      if (!lossless_ || give_up_.load(std::memory_order_relaxed)) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      std::this_thread::yield();  // sim clock: virtual time waits for the disk
    }
    const std::size_t i = tail % slots_.size();
    type_.copy(slots_[i], value);
    times_[i] = now;
    tail_.store(tail + 1, std::memory_order_release);
  }

  // The consumer: the writer thread. Calls f(value, time) for the oldest sample, if any.
  template <class F>
  bool Take(F&& f) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return false;
    const std::size_t i = head % slots_.size();
    f(slots_[i], times_[i]);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  const std::string& topic() const { return topic_; }
  const TypeOps& type() const { return type_; }
  const ros2::Mapping* mapping() const { return mapping_; }
  std::vector<std::uint16_t> channels;  ///< MCAP channel per part (one for JSON)
  std::atomic<std::uint64_t> recorded{0};
  std::atomic<std::uint64_t> bytes{0};
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  const std::string topic_;
  const TypeOps& type_;
  const ros2::Mapping* const mapping_;
  const bool lossless_;
  const std::atomic<bool>& give_up_;
  std::vector<void*> slots_;
  std::vector<TimeNs> times_;
  alignas(64) std::atomic<std::uint64_t> head_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
  alignas(64) std::atomic<std::uint64_t> dropped_{0};
};

Recorder::Recorder(RecordOptions options, std::function<void(const std::string&)> on_failure)
    : options_(std::move(options)), on_failure_(std::move(on_failure)) {}

Recorder::~Recorder() {
  if (thread_.joinable()) {
    stop_.store(true);
    thread_.join();
  }
}

bool Recorder::Recordable(const TypeOps& type) {
  return ros2::FindMapping(type.name, type.version) != nullptr || type.description != nullptr;
}

rsoi::detail::ChannelWriter* Recorder::AddStream(const std::string& topic, const TypeOps& type, double rate_hz) {
  if (!Recordable(type)) {
    throw std::invalid_argument(FullTypeName(type.name, type.version) +
                                " has neither a ROS 2 mapping nor a field list");
  }
  const std::size_t depth =
      options_.queue_depth > 0
          ? options_.queue_depth
          : std::max<std::size_t>(16, static_cast<std::size_t>(std::ceil(rate_hz * options_.queue_seconds)));
  taps_.push_back(std::make_unique<Tap>(topic, type, ros2::FindMapping(type.name, type.version), depth,
                                        options_.lossless, failed_));
  return taps_.back().get();
}

void Recorder::Start(const std::map<std::string, std::string>& metadata) {
  mcap::WriterOptions w;
  w.profile = "ros2";
  w.library = "rsoi " + std::string(metadata.count("version") ? metadata.at("version") : "");
  w.compression = options_.compression;
  w.chunk_size = options_.chunk_size;
  writer_.Open(options_.path, w);
  std::map<std::string, std::uint16_t> schemas;
  auto schema = [&](const std::string& name, const std::string& encoding, const std::string& data) {
    auto it = schemas.find(name);
    if (it == schemas.end()) it = schemas.emplace(name, writer_.AddSchema(name, encoding, data)).first;
    return it->second;
  };
  const std::map<std::string, std::string> ros_metadata{{"offered_qos_profiles", kOfferedQos}};
  for (auto& tap : taps_) {
    const std::string full = FullTypeName(tap->type().name, tap->type().version);
    if (const ros2::Mapping* m = tap->mapping()) {
      for (const auto& part : m->parts) {
        const std::uint16_t s = schema(std::string(part.type), "ros2msg", ros2::MsgSchema(part.type));
        auto meta = ros_metadata;
        meta["rsoi_type"] = full;
        tap->channels.push_back(writer_.AddChannel(s, tap->topic() + std::string(part.suffix), "cdr", meta));
      }
    } else {
      const std::string json_schema = R"({"title":")" + full + R"(","type":"object"})";
      const std::uint16_t s = schema(full, "jsonschema", json_schema);
      tap->channels.push_back(writer_.AddChannel(s, tap->topic(), "json", {{"rsoi_type", full}}));
    }
  }
  writer_.AddMetadata("rsoi", metadata);
  thread_ = std::thread([this] { Loop(); });
}

void Recorder::Fail(const std::string& what) {
  {
    std::lock_guard<std::mutex> lock(error_mutex_);
    if (failed_.load()) return;
    error_ = what;
    failed_.store(true);
  }
  if (on_failure_) on_failure_(what);
}

bool Recorder::DrainOnce() {
  bool any = false;
  for (auto& tap : taps_) {
    // A bounded batch per tap and pass, so a busy image stream cannot starve the 1 kHz ones.
    for (int n = 0; n < 64; ++n) {
      const bool took = tap->Take([&](void* value, TimeNs now) {
        if (failed_.load(std::memory_order_relaxed)) return;  // drained, not written: counted below
        try {
          const auto log_time = static_cast<std::uint64_t>(now < 0 ? 0 : now);
          if (const ros2::Mapping* m = tap->mapping()) {
            const msg::Header& h = m->header(value);
            const auto publish = static_cast<std::uint64_t>(h.stamp_ns < 0 ? 0 : h.stamp_ns);
            ros2::CdrWriter cdr(buffer_);
            for (std::size_t part = 0; part < m->parts.size(); ++part) {
              m->encode(value, part, 0, cdr);
              writer_.Write(tap->channels[part], static_cast<std::uint32_t>(h.seq), log_time, publish, buffer_.data(),
                            buffer_.size());
              tap->bytes.fetch_add(buffer_.size(), std::memory_order_relaxed);
            }
          } else {
            text_.clear();
            msg::AppendJson(tap->type(), value, text_);
            writer_.Write(tap->channels[0], 0, log_time, log_time, reinterpret_cast<const std::uint8_t*>(text_.data()),
                          text_.size());
            tap->bytes.fetch_add(text_.size(), std::memory_order_relaxed);
          }
          tap->recorded.fetch_add(1, std::memory_order_relaxed);
        } catch (const std::exception& e) {
          Fail(e.what());
        }
      });
      if (!took) break;
      any = true;
    }
  }
  return any;
}

void Recorder::Loop() {
  while (!stop_.load(std::memory_order_acquire)) {
    const bool any = DrainOnce();
    file_bytes_.store(writer_.bytes_written(), std::memory_order_relaxed);
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  while (DrainOnce()) {
  }
  file_bytes_.store(writer_.bytes_written(), std::memory_order_relaxed);
}

void Recorder::Finish(const nlohmann::json& summary) {
  if (finished_) return;
  finished_ = true;
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    thread_.join();
  }
  if (!writer_.is_open()) return;
  try {
    if (!failed_) writer_.AddMetadata("rsoi_summary", {{"summary", summary.dump()}});
    writer_.Close();
  } catch (const std::exception& e) {
    Fail(e.what());
  }
  file_bytes_.store(writer_.bytes_written(), std::memory_order_relaxed);
}

std::string Recorder::error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return failed_ ? error_ : std::string();
}

std::vector<StreamStats> Recorder::Streams() const {
  std::vector<StreamStats> out;
  for (const auto& tap : taps_) {
    StreamStats s;
    s.topic = tap->topic();
    s.type = FullTypeName(tap->type().name, tap->type().version);
    if (tap->mapping()) {
      std::vector<std::string_view> parts;
      for (const auto& p : tap->mapping()->parts) parts.push_back(p.type);
      s.ros_type = fmt::format("{}", fmt::join(parts, ","));
    } else {
      s.ros_type = "json";
    }
    s.recorded = tap->recorded.load();
    s.dropped = tap->dropped();
    s.bytes = tap->bytes.load();
    out.push_back(std::move(s));
  }
  return out;
}

nlohmann::json Recorder::Summary() const {
  nlohmann::json streams = nlohmann::json::array();
  std::uint64_t messages = 0, dropped = 0, bytes = 0;
  for (const auto& s : Streams()) {
    streams.push_back({{"topic", s.topic},
                       {"type", s.type},
                       {"ros_type", s.ros_type},
                       {"recorded", s.recorded},
                       {"dropped", s.dropped},
                       {"bytes", s.bytes}});
    messages += s.recorded;
    dropped += s.dropped;
    bytes += s.bytes;
  }
  nlohmann::json j{{"file", options_.path}, {"compression", std::string(mcap::ToString(options_.compression))},
                   {"recorded", messages},  {"dropped", dropped},
                   {"bytes", bytes},        {"file_bytes", file_bytes_.load(std::memory_order_relaxed)},
                   {"streams", streams}};
  std::lock_guard<std::mutex> lock(error_mutex_);
  if (failed_) j["error"] = error_;
  return j;
}

}  // namespace rsoi::framework
