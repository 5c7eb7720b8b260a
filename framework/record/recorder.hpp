#pragma once
/// @file
/// Records a deployment's port streams to an MCAP file that Foxglove, PlotJuggler and `ros2 bag`
/// open: one channel per recorded output port, named like a ROS topic (`/slave/measured_cp`),
/// typed by the one ROS 2 mapping (libraries/ros2) and CDR-encoded; types without a ROS 2
/// mapping but with a field list go as JSON. Log time is runtime time; publish time the header's
/// stamp; the MCAP sequence the header's seq.
///
/// The tick never waits on the disk (DESIGN §11): each recorded port gets a tap, a bounded
/// single-producer/single-consumer ring of pre-made values the port's writes are copied into
/// (no allocation for fixed-size messages, no pixel copy for shared payloads); one writer thread
/// encodes, compresses and writes. Under the real clock a full ring drops the newest sample and
/// counts it; under the sim clock time is virtual, so the tick waits for room instead and a
/// recording is complete and deterministic.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "rsoi/mcap/mcap.hpp"
#include "rsoi/ports.hpp"
#include "rsoi/ros2/mapping.hpp"

namespace rsoi::framework {

struct RecordOptions {
  std::string path;  ///< the .mcap file
  /// Output ports to record ("instance.port"); empty: every output port that feeds a connection.
  std::vector<std::string> ports;
  mcap::Compression compression = mcap::Compression::kZstd;
  std::uint64_t chunk_size = 4u << 20;  ///< uncompressed bytes per chunk
  std::size_t queue_depth = 0;          ///< samples per tap; 0: queue_seconds at the port's rate
  double queue_seconds = 2.0;           ///< how long the writer may stall before a real-clock tap drops
  bool critical = false;                ///< a failed recording stops the deployment
  bool lossless = false;                ///< wait for room instead of dropping (the sim clock)
  bool compression_set = false;         ///< from the command line: compression overrides the manifest's
  bool chunk_size_set = false;          ///< from the command line: chunk_size overrides the manifest's
};

/// Per-stream counters, for the summary.
struct StreamStats {
  std::string topic;
  std::string type;      ///< "rsoi.msg.Pose/1"
  std::string ros_type;  ///< "geometry_msgs/msg/PoseStamped" (or "json")
  std::uint64_t recorded = 0;
  std::uint64_t dropped = 0;  ///< real clock: ring full
  std::uint64_t bytes = 0;    ///< encoded message bytes, before compression
};

class Recorder {
 public:
  /// `on_failure` is called once, from the writer thread, when the file cannot be written.
  Recorder(RecordOptions options, std::function<void(const std::string&)> on_failure);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// True when values of this type can be recorded (a ROS 2 mapping or a field list).
  static bool Recordable(const TypeOps& type);
  /// A tap for one output port, to be added as one of its writers; owned by the recorder.
  /// Before Start() only. Throws std::invalid_argument for a type that is not Recordable.
  /// `rate_hz`: how often the port is written (sizes the ring when queue_depth is 0).
  rsoi::detail::ChannelWriter* AddStream(const std::string& topic, const TypeOps& type, double rate_hz = 1000.0);

  /// Opens the file (throws mcap::Error naming it), writes the metadata records, starts the
  /// writer thread.
  void Start(const std::map<std::string, std::string>& metadata);
  /// Drains every tap, writes `summary` as a metadata record, closes the file. Idempotent.
  void Finish(const nlohmann::json& summary);

  /// {"file", "compression", "messages", "dropped", "bytes", "file_bytes", "error", "streams": [...]}.
  nlohmann::json Summary() const;
  std::vector<StreamStats> Streams() const;
  /// Why the file could not be written ("" while it could).
  std::string error() const;

 private:
  class Tap;
  void Loop();
  bool DrainOnce();
  void Fail(const std::string& what);

  RecordOptions options_;
  std::function<void(const std::string&)> on_failure_;
  mcap::Writer writer_;
  std::vector<std::unique_ptr<Tap>> taps_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> failed_{false};
  std::atomic<std::uint64_t> file_bytes_{0};  // the writer's bytes_written(), published by its thread
  mutable std::mutex error_mutex_;
  std::string error_;  // under error_mutex_
  bool finished_ = false;
  std::vector<std::uint8_t> buffer_;  // one encoded message, reused
  std::string text_;                  // one JSON message, reused
};

/// "/<instance>/<port>" with every character a ROS name may not hold replaced by '_'.
std::string RosTopicName(std::string_view instance, std::string_view port);

}  // namespace rsoi::framework
