// mcap_player: channels of an MCAP recording played onto typed ports in recorded time order.
//
// Each tick publishes every message whose log time falls before the next tick, so a consumer
// that ran in the recorded run at time t (any rate) sees, at t, the very samples it saw then:
// their headers as recorded (stamp, frame, sequence from the MCAP record), their values exact
// through the ROS 2 mapping. A file is read by a thread of its own that decodes ahead into a
// bounded queue; the tick takes from it and under the sim clock waits for it (virtual time), so
// a replay is deterministic.
#include <algorithm>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include <rsoi/mcap/mcap.hpp>
#include <rsoi/ros2/mapping.hpp>
#include <rsoi/rsoi.hpp>

namespace {

using rsoi::CallbackReturn;
using rsoi::StepResult;
using rsoi::TimeNs;

/// One output: its port, the mapping of its type and the value the parts are decoded into.
struct Output {
  std::string name;
  const rsoi::TypeOps* type = nullptr;
  const rsoi::ros2::Mapping* mapping = nullptr;
  std::function<void(const void*)> write;
};

/// A decoded sample, ready for its port.
struct Sample {
  std::size_t output = 0;
  TimeNs log_time = 0;
  std::shared_ptr<void> value;
};

class McapPlayer final : public rsoi::Component {
 public:
  McapPlayer() {
    Add(DeclareOutput<rsoi::msg::Pose>("pose", {.units = "m, unit quaternion"}));
    Add(DeclareOutput<rsoi::msg::Pose>("pose_2", {.units = "m, unit quaternion"}));
    Add(DeclareOutput<rsoi::msg::Twist>("twist", {.units = "m/s, rad/s"}));
    Add(DeclareOutput<rsoi::msg::Twist>("twist_2", {.units = "m/s, rad/s"}));
    Add(DeclareOutput<rsoi::msg::Wrench>("wrench", {.units = "N, N m"}));
    Add(DeclareOutput<rsoi::msg::Wrench>("wrench_2", {.units = "N, N m"}));
    Add(DeclareOutput<rsoi::msg::Transform>("transform", {.units = "m, unit quaternion"}));
    Add(DeclareOutput<rsoi::msg::Transform>("transform_2", {.units = "m, unit quaternion"}));
    Add(DeclareOutput<rsoi::msg::Vector3>("vector3", {.units = "as recorded"}));
    Add(DeclareOutput<rsoi::msg::JointState>("joint_state", {.units = "rad, rad/s, N m"}));
    Add(DeclareOutput<rsoi::msg::OperatingState>("operating_state", {}));
    Add(DeclareOutput<rsoi::msg::ContactEvent>("contact", {.units = "m, N"}));
    Add(DeclareOutput<rsoi::msg::TissueEstimate>("estimate", {.units = "SI"}));
    Add(DeclareOutput<rsoi::msg::StereoImage>("stereo", {.units = "px"}));
    Add(DeclareOutput<rsoi::msg::Image>("image", {.units = "px"}));
    Add(DeclareOutput<rsoi::msg::CameraInfo>("camera_info", {.units = "px, m"}));
    Add(DeclareOutput<rsoi::msg::PointCloud>("point_cloud", {.units = "m"}));
  }
  ~McapPlayer() override { StopReader(); }

 protected:
  CallbackReturn OnConfigure(const rsoi::Config& config) override {
    file_ = FindDataFile(config.Get<std::string>("file"));
    offset_ns_ = rsoi::FromSeconds(config.Get<double>("time_offset_s", 0.0));
    rsoi::mcap::FileInfo info;
    try {
      info = rsoi::mcap::ReadInfo(file_);
    } catch (const std::exception& e) {
      config.Fail("file", e.what());
    }
    // channel id -> (output, part)
    channel_to_.clear();
    const rsoi::Config topics = config.Get<rsoi::Config>("topics");
    for (const std::string& port : topics.Keys()) {
      const auto out = std::find_if(outputs_.begin(), outputs_.end(), [&](const Output& o) { return o.name == port; });
      if (out == outputs_.end()) topics.Fail(port, "no output port named \"" + port + "\"");
      const std::string topic = topics.Get<std::string>(port);
      for (std::size_t part = 0; part < out->mapping->parts.size(); ++part) {
        const std::string name = topic + std::string(out->mapping->parts[part].suffix);
        const std::string want(out->mapping->parts[part].type);
        const auto c = std::find_if(info.channels.begin(), info.channels.end(),
                                    [&](const rsoi::mcap::ChannelInfo& ch) { return ch.topic == name; });
        if (c == info.channels.end()) topics.Fail(port, "no channel " + name + " in " + file_ + Candidates(info, want));
        if (c->schema_name != want || c->message_encoding != "cdr") {
          topics.Fail(port, "channel " + name + " holds " + c->schema_name + " (" + c->message_encoding +
                                "), but port " + port + " plays " + want + " (cdr)" + Candidates(info, want));
        }
        channel_to_[c->id] = {static_cast<std::size_t>(out - outputs_.begin()), part};
      }
    }
    return CallbackReturn::kSuccess;
  }

  CallbackReturn OnActivate() override {
    StopReader();
    queue_.clear();
    done_ = false;
    error_.clear();
    reader_ = std::thread([this] { ReadAhead(); });
    return CallbackReturn::kSuccess;
  }

  StepResult OnStep() override {
    // Everything logged before the next tick, in log-time order.
    const TimeNs horizon = Now() + std::max<TimeNs>(period(), 1) + offset_ns_;
    while (true) {
      Sample s;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [&] { return !queue_.empty() || done_; });
        if (queue_.empty()) {
          if (!error_.empty()) throw std::runtime_error(error_);
          break;
        }
        if (queue_.front().log_time >= horizon) break;
        s = std::move(queue_.front());
        queue_.pop_front();
      }
      room_.notify_one();
      if (s.log_time >= offset_ns_) outputs_[s.output].write(s.value.get());
      ++played_;
    }
    return StepResult::kOk;
  }

  CallbackReturn OnDeactivate() override {
    StopReader();
    Log(rsoi::LogLevel::kInfo, std::to_string(played_) + " messages played from " + file_);
    return CallbackReturn::kSuccess;
  }

 private:
  template <class T>
  void Add(rsoi::OutputPort<T>& port) {
    Output o;
    o.name = port.name();
    o.type = &rsoi::TypeOpsOf<T>();
    o.mapping = rsoi::ros2::FindMapping(T::kTypeName, T::kTypeVersion);
    o.write = [&port](const void* v) { port.Write(*static_cast<const T*>(v)); };
    outputs_.push_back(std::move(o));
  }

  static std::string Candidates(const rsoi::mcap::FileInfo& info, const std::string& type) {
    std::string list;
    for (const auto& c : info.channels) {
      if (c.schema_name == type) list += (list.empty() ? "" : ", ") + c.topic;
    }
    return list.empty() ? " (it has no " + type + " channel)" : " (its " + type + " channels: " + list + ")";
  }

  // The reader thread: decodes ahead into the bounded queue; a multi-part value (a stereo pair,
  // a stereo camera model) is queued once its last part is decoded.
  void ReadAhead() {
    try {
      rsoi::mcap::MessageReader reader(file_);
      std::map<std::size_t, std::shared_ptr<void>> partial;  // by output
      rsoi::mcap::Message m;
      while (!stop_ && reader.Next(m)) {
        const auto it = channel_to_.find(m.channel_id);
        if (it == channel_to_.end()) continue;
        const auto [index, part] = it->second;
        const Output& out = outputs_[index];
        auto& value = partial[index];
        if (!value || part == 0) {
          const rsoi::TypeOps* type = out.type;
          value = std::shared_ptr<void>(type->create(), [type](void* p) { type->destroy(p); });
        }
        rsoi::ros2::CdrReader cdr(m.data.data(), m.data.size());
        out.mapping->decode(cdr, part, 0, value.get());
        out.mapping->header(value.get()).seq = m.sequence;
        if (part + 1 < out.mapping->parts.size()) continue;
        std::unique_lock<std::mutex> lock(mutex_);
        room_.wait(lock, [&] { return queue_.size() < kDepth || stop_; });
        queue_.push_back(Sample{index, static_cast<TimeNs>(m.log_time), std::move(value)});
        value.reset();
        ready_.notify_one();
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = file_ + ": " + e.what();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    ready_.notify_all();
  }

  void StopReader() {
    if (!reader_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    room_.notify_all();
    reader_.join();
    stop_ = false;
  }

  static constexpr std::size_t kDepth = 256;
  std::vector<Output> outputs_;
  std::string file_;
  TimeNs offset_ns_ = 0;
  std::map<std::uint16_t, std::pair<std::size_t, std::size_t>> channel_to_;
  std::thread reader_;
  std::mutex mutex_;
  std::condition_variable ready_, room_;
  std::deque<Sample> queue_;
  bool done_ = false;
  bool stop_ = false;
  std::string error_;
  std::uint64_t played_ = 0;
};

}  // namespace

RSOI_PLUGIN(McapPlayer, "mcap_player", "1.0.0")
