#pragma once
/// @file
/// The live view of a running deployment (`rsoi run --serve`): one HTTP + WebSocket server on a
/// thread of its own (Boost.Beast), serving
/// - `/`, a page of its own (compiled in): the graph, every instance's state, rate, p99 step time,
///   deadline misses and errors and every connection's samples, drops and stale events, updated
///   live; the latest image of any Image port as a JPEG stream (`/stream/<channel>.mjpeg`); a plot
///   of any numeric field; the manifest's modes as buttons (`POST /api/mode`) with their ModeAck;
/// - the Foxglove WebSocket protocol (`foxglove.websocket.v1`): every output port of this
///   process (so every connection from here, and ports nobody reads, like a camera's), and
///   `runtime.mode_ack`, advertised as a channel; a subscribed channel streams its
///   samples, CDR-encoded with the one ROS 2 mapping (`ros2msg` schemas, so Foxglove's Image, 3D,
///   Plot and Raw Messages panels read them as they read a ROS 2 bag), JSON for types without
///   one; `clientPublish` of `/runtime/mode_command` (JSON `{"mode": ...}`) switches the mode.
///
/// The tick never waits for the server: each watched port has a tap (a ChannelWriter on the port)
/// with a small lock-free ring of values made once; a port nobody watches costs one relaxed load
/// per write; non-image ports are decimated in runtime time to `scalar_rate_hz`, images go at
/// their own rate. The server thread drains the taps, encodes once per sample and queues the
/// frame to each subscribed client, bounded per client: a slow or dead client drops its own
/// samples, counted in the summary, and slows nobody else.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "exec/local_instances.hpp"
#include "exec/modes.hpp"
#include "exec/run_options.hpp"
#include "exec/wiring.hpp"
#include "manifest/manifest.hpp"

namespace rsoi::framework {

/// Parses `--serve`'s "[ADDR:]PORT" ("8765", "0.0.0.0:8765", "[::1]:8765"; "" is the default
/// address and port). Throws std::invalid_argument saying what was expected.
ServeOptions ParseServeAddress(std::string_view text);

/// True for 127.0.0.0/8 and ::1.
bool IsLoopbackAddress(std::string_view address);

/// What the live view reads; owned by the deployment, outliving the view.
struct LiveSources {
  const ValidatedDeployment* validated = nullptr;
  const LocalInstances* local = nullptr;
  ModeCoordinator* modes = nullptr;
  const Wiring* wiring = nullptr;
  const std::atomic<TimeNs>* now = nullptr;  ///< the runtime's time, published each tick
  std::string graph_svg;                     ///< "" when Graphviz was not found
  std::string process;
};

class LiveView {
 public:
  /// Taps the ports; call before the run. Throws std::invalid_argument for a bad option.
  LiveView(LiveSources sources, ServeOptions options);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  /// Listens and starts the server thread. Throws std::runtime_error ("cannot listen on
  /// 127.0.0.1:8765: Address already in use").
  void Start();
  /// Closes every client and joins the thread; idempotent. The summary stays.
  void Stop();
  /// The address it listens on, with the port actually bound ("http://127.0.0.1:8765/").
  std::string url() const;
  std::uint16_t port() const;
  /// {"url", "channels", "clients_total", "clients": [...], "client_drops", "tap_drops",
  /// "refused"}; any thread (while the server runs, made on its thread).
  nlohmann::json Summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rsoi::framework
