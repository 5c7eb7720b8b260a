#pragma once
/// @file
/// The live view's inside, shared by its two halves: live_view.cpp (taps, channels, state, the
/// API's data) and sessions.cpp (the network: HTTP, the Foxglove WebSocket, image streams).
/// Private to framework/serve.

#include "serve/live_view.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "exec/run_report.hpp"
#include "record/recorder.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/text.hpp"
#include "rsoi/msg/vision.hpp"
#include "rsoi/ros2/mapping.hpp"
#include "serve/client_protocol.hpp"
#include "serve/jpeg.hpp"
#include "serve/live_tap.hpp"
#include "serve/web_assets.hpp"
#include "transport/intra/channel.hpp"
#include "transport/transport.hpp"

namespace rsoi::framework {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;

namespace live {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
inline constexpr auto kPollPeriod = std::chrono::milliseconds(5);
inline constexpr auto kPlotInterest = std::chrono::seconds(5);  // a plot keeps its channel watched this long
inline constexpr std::size_t kPlotSamples = 1000;               // per channel, for the page's plot
inline constexpr std::size_t kAcksKept = 20;
inline constexpr std::size_t kMaxClients = 32;  // WebSocket and image-stream clients at once

inline std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

enum class ImageKind { kNone, kImage, kStereo };

struct TapInfo {
  std::string port;   // "camera.stereo"
  std::string topic;  // "/camera/stereo"
  const TypeOps* type = nullptr;
  const ros2::Mapping* mapping = nullptr;
  ImageKind image = ImageKind::kNone;
  std::unique_ptr<LiveTap> tap;
  std::vector<std::uint32_t> channels;  // per part
  bool always = false;                  // runtime.mode_ack: always watched
  // The page's plot: the last samples as JSON, while someone asked within kPlotInterest.
  std::int64_t plot_until_ns = 0;
  std::deque<std::pair<std::uint64_t, std::string>> plot;  // (seq, {"t":..,"v":..})
  std::uint64_t plot_seq = 0;
};

struct Channel {
  std::uint32_t id = 0;
  std::size_t tap = 0;
  std::size_t part = 0;
  std::string topic;
  std::string encoding;  // "cdr" | "json"
  std::string schema_name;
  std::string schema_encoding;  // "ros2msg" | "jsonschema"
  std::string schema;
  bool image = false;
  // The page's image stream: the latest JPEG, made only while a stream is open.
  std::shared_ptr<const std::string> jpeg;
  std::uint64_t jpeg_seq = 0;
  std::size_t mjpeg_viewers = 0;
  bool jpeg_warned = false;
};

/// An input marked `"remote_input": true`: written by clients (clientPublish, CDR of its ROS 2
/// type) through a `latest` channel of its own; the server thread is its only writer.
struct RemoteInput {
  std::string port;   // "robot.target"
  std::string topic;  // "/robot/target"
  std::string ros_type;
  const TypeOps* type = nullptr;
  const ros2::Mapping* mapping = nullptr;
  std::unique_ptr<IntraChannel> channel;
  void* value = nullptr;  // the decoded sample (server thread)
  std::uint64_t received = 0;
  std::uint64_t rejected = 0;  // bad CDR or a non-finite field: never handed to the instance
  RemoteInput() = default;
  RemoteInput(RemoteInput&& o) noexcept
      : port(std::move(o.port)),
        topic(std::move(o.topic)),
        ros_type(std::move(o.ros_type)),
        type(o.type),
        mapping(o.mapping),
        channel(std::move(o.channel)),
        value(std::exchange(o.value, nullptr)),
        received(o.received),
        rejected(o.rejected) {}
  RemoteInput& operator=(RemoteInput&&) = delete;
  RemoteInput(const RemoteInput&) = delete;
  RemoteInput& operator=(const RemoteInput&) = delete;
  ~RemoteInput() {
    if (value != nullptr) type->destroy(value);
  }
};

/// A client's counters, for the summary and the page.
struct ClientStats {
  std::uint64_t id = 0;
  std::string kind;  // "foxglove" | "mjpeg"
  std::string remote;
  std::int64_t connected_ns = 0;
  std::int64_t closed_ns = 0;
  std::uint64_t sent = 0;     // data frames written
  std::uint64_t dropped = 0;  // data frames dropped: its queue was full
  std::uint64_t bytes = 0;
  std::size_t subscriptions = 0;
  json ToJson(std::int64_t t0) const {
    json j = {{"id", id},
              {"kind", kind},
              {"remote", remote},
              {"sent", sent},
              {"dropped", dropped},
              {"bytes", bytes},
              {"subscriptions", subscriptions},
              {"connected_s", static_cast<double>(connected_ns - t0) * 1e-9}};
    if (closed_ns != 0) j["closed_s"] = static_cast<double>(closed_ns - t0) * 1e-9;
    return j;
  }
};

inline std::string Remote(const tcp::socket& s) {
  beast::error_code ec;
  const auto ep = s.remote_endpoint(ec);
  if (ec) return "?";
  return ep.address().to_string() + ":" + std::to_string(ep.port());
}

/// "a=1&token=x" -> value of `key` ("" when absent). Values are taken as they are (no %-decoding
/// beyond what a token or a number needs).
inline std::string QueryValue(std::string_view target, std::string_view key) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return "";
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view kv = rest.substr(0, amp);
    const auto eq = kv.find('=');
    if (kv.substr(0, eq) == key) return eq == std::string_view::npos ? "" : std::string(kv.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return "";
}

inline std::string_view PathOf(std::string_view target) { return target.substr(0, target.find('?')); }

inline bool ConstantTimeEqual(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

inline void PutLe(std::uint8_t* p, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace live

using live::Channel;
using live::ClientStats;
using live::RemoteInput;
using live::TapInfo;

struct LiveView::Impl {
  Impl(LiveSources s, ServeOptions o)
      : sources(std::move(s)), options(std::move(o)), acceptor(ioc), timer(ioc), stop_timer(ioc) {}

  class WsSession;
  class MjpegSession;
  class HttpSession;

  LiveSources sources;
  ServeOptions options;
  std::vector<TapInfo> taps;
  std::vector<Channel> channels;
  std::vector<RemoteInput> remote_inputs;
  json advertise;  // the advertise message, made once
  json info;       // /api/info, made once

  asio::io_context ioc;
  tcp::acceptor acceptor;
  asio::steady_timer timer;
  asio::steady_timer stop_timer;
  std::thread thread;
  std::atomic<bool> started{false};
  std::atomic<bool> stopped{false};
  std::uint16_t bound_port = 0;
  std::int64_t t0_ns = live::SteadyNs();

  // Server-thread state.
  std::vector<std::shared_ptr<WsSession>> ws_sessions;
  std::vector<std::shared_ptr<MjpegSession>> mjpeg_sessions;
  std::vector<ClientStats> closed_clients;
  std::uint64_t next_client_id = 1;
  std::uint64_t clients_total = 0;
  std::uint64_t refused = 0;      // bad token, bad subprotocol
  std::deque<std::string> acks;   // the last mode acks as JSON
  std::string text;               // scratch for JSON rendering
  std::vector<std::uint8_t> cdr;  // scratch for CDR
  json final_summary;             // kept by Stop()

  void BuildChannels();
  void Run();
  void Accept();
  void Poll();
  void Drain(TapInfo& t);
  void UpdateWanted();
  bool Authorized(const http::request<http::string_body>& req) const;
  http::response<http::string_body> Handle(const http::request<http::string_body>& req);
  json State();
  json SummaryNow() const;
  void Forget(const WsSession* s);
  void Forget(const MjpegSession* s);
  // The clients, for the data side (sessions.cpp): whether any subscribes to channel `c`; a frame
  // for every subscription to it; the channel's new JPEG for its open streams; every open
  // client's counters; closing them all.
  bool AnySubscribed(std::uint32_t c) const;
  void OfferFrame(std::uint32_t c, std::uint64_t log_time,
                  const std::shared_ptr<const std::vector<std::uint8_t>>& frame);
  void OfferJpeg(std::uint32_t c);
  std::vector<ClientStats> OpenClients() const;
  void CloseClients();
  /// A client's sample for remote input `i`; "" when it was handed over, else why not.
  std::string Deliver(std::size_t i, std::string_view payload);
  /// What a WebSocket client's protocol needs of the view: channels, remote inputs, Deliver.
  live::ClientHost MakeClientHost();
};

// A Foxglove WebSocket client.

}  // namespace rsoi::framework
