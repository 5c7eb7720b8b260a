#include "serve/live_view.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <future>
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
using rsoi::detail::PortAccess;

namespace {

constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
constexpr auto kPollPeriod = std::chrono::milliseconds(5);
constexpr auto kPlotInterest = std::chrono::seconds(5);  // a plot keeps its channel watched this long
constexpr std::size_t kPlotSamples = 1000;               // per channel, for the page's plot
constexpr std::size_t kAcksKept = 20;
constexpr std::size_t kMaxClients = 32;  // WebSocket and image-stream clients at once

std::int64_t SteadyNs() {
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

std::string Remote(const tcp::socket& s) {
  beast::error_code ec;
  const auto ep = s.remote_endpoint(ec);
  if (ec) return "?";
  return ep.address().to_string() + ":" + std::to_string(ep.port());
}

/// "a=1&token=x" -> value of `key` ("" when absent). Values are taken as they are (no %-decoding
/// beyond what a token or a number needs).
std::string QueryValue(std::string_view target, std::string_view key) {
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

std::string_view PathOf(std::string_view target) { return target.substr(0, target.find('?')); }

bool ConstantTimeEqual(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

void PutLe(std::uint8_t* p, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

ServeOptions ParseServeAddress(std::string_view text) {
  ServeOptions o;
  if (text.empty()) return o;
  std::string_view port_text = text;
  if (text.front() == '[') {  // [IPv6]:PORT
    const auto close = text.find(']');
    if (close == std::string_view::npos || close + 1 >= text.size() || text[close + 1] != ':')
      throw std::invalid_argument("--serve " + std::string(text) + ": expected [ADDR:]PORT, e.g. [::1]:8765");
    o.address = std::string(text.substr(1, close - 1));
    port_text = text.substr(close + 2);
  } else if (const auto colon = text.rfind(':'); colon != std::string_view::npos) {
    o.address = std::string(text.substr(0, colon));
    port_text = text.substr(colon + 1);
  }
  beast::error_code ec;
  (void)asio::ip::make_address(o.address, ec);
  if (ec) {
    throw std::invalid_argument("--serve " + std::string(text) + ": \"" + o.address +
                                "\" is not an IP address (expected [ADDR:]PORT, e.g. 127.0.0.1:8765 or 0.0.0.0:8765)");
  }
  unsigned long port = 0;
  const bool digits = !port_text.empty() && port_text.size() <= 5 &&
                      std::all_of(port_text.begin(), port_text.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (digits) port = std::stoul(std::string(port_text));
  if (!digits || port > 65535) {
    throw std::invalid_argument("--serve " + std::string(text) + ": \"" + std::string(port_text) +
                                "\" is not a port (expected 0-65535; 0 picks a free one)");
  }
  o.port = static_cast<std::uint16_t>(port);
  return o;
}

bool IsLoopbackAddress(std::string_view address) {
  beast::error_code ec;
  const auto a = asio::ip::make_address(std::string(address), ec);
  return !ec && a.is_loopback();
}

// ---------------------------------------------------------------------------------------------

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
  std::int64_t t0_ns = SteadyNs();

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
  /// A client's sample for remote input `i`; "" when it was handed over, else why not.
  std::string Deliver(std::size_t i, std::string_view payload);
};

// A Foxglove WebSocket client.
class LiveView::Impl::WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(Impl& impl, tcp::socket socket, std::uint64_t id) : impl_(impl), ws_(std::move(socket)) {
    stats_.id = id;
    stats_.kind = "foxglove";
    stats_.remote = Remote(beast::get_lowest_layer(ws_).socket());
    stats_.connected_ns = SteadyNs();
  }

  void Start(http::request<http::string_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, std::string(kSubprotocol));
      res.set(http::field::server, "rsoi");
    }));
    ws_.read_message_max(1u << 20);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->Close();
      self->OnOpen();
    });
  }

  /// A data frame for every subscription of this client to `channel`.
  void Offer(std::uint32_t channel, std::uint64_t log_time,
             const std::shared_ptr<const std::vector<std::uint8_t>>& data) {
    for (const auto& [sub, ch] : subscriptions_) {
      if (ch != channel) continue;
      if (data_frames_ >= impl_.options.client_queue_frames ||
          data_bytes_ + data->size() > impl_.options.client_queue_bytes) {
        ++stats_.dropped;
        continue;
      }
      Out o;
      o.head[0] = 0x01;
      PutLe(&o.head[1], sub, 4);
      PutLe(&o.head[5], log_time, 8);
      o.payload = data;
      ++data_frames_;
      data_bytes_ += data->size();
      Queue(std::move(o));
    }
  }
  bool Subscribed(std::uint32_t channel) const {
    return std::any_of(subscriptions_.begin(), subscriptions_.end(),
                       [&](const auto& s) { return s.second == channel; });
  }
  void Close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
    stats_.closed_ns = SteadyNs();
    stats_.subscriptions = subscriptions_.size();
    impl_.Forget(this);
  }
  ClientStats stats() const {
    ClientStats s = stats_;
    s.subscriptions = subscriptions_.size();
    return s;
  }

 private:
  struct Out {
    bool text = false;
    std::string text_data;
    std::array<std::uint8_t, 13> head{};
    std::shared_ptr<const std::vector<std::uint8_t>> payload;
  };

  void OnOpen() {
    json server_info = {{"op", "serverInfo"},
                        {"name", "rsoi " + impl_.sources.validated->manifest.name},
                        {"capabilities", json::array({"clientPublish"})},
                        {"supportedEncodings", json::array({"json"})},
                        {"metadata",
                         {{"manifest", impl_.sources.validated->manifest.file},
                          {"clock", impl_.sources.validated->manifest.clock == ClockKind::kSim ? "sim" : "real"}}},
                        {"sessionId", std::to_string(impl_.t0_ns)}};
    SendText(server_info.dump());
    SendText(impl_.advertise.dump());
    Read();
  }

  void Read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->Close();
      self->OnMessage();
      self->Read();
    });
  }

  void Status(int level, const std::string& message) {
    SendText(json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
  }

  void OnMessage() {
    const auto bytes = in_.data();
    const std::string_view data(static_cast<const char*>(bytes.data()), bytes.size());
    if (!ws_.got_text()) {
      OnBinary(data);
    } else {
      OnText(data);
    }
    in_.consume(in_.size());
  }

  void OnText(std::string_view data) {
    const json msg = json::parse(data, nullptr, false);
    if (!msg.is_object() || !msg.contains("op") || !msg["op"].is_string()) {
      return Status(2, "expected a JSON object with an \"op\"");
    }
    const std::string op = msg["op"];
    try {
      if (op == "subscribe") {
        for (const auto& s : msg.at("subscriptions")) {
          const auto sub = s.at("id").get<std::uint32_t>();
          const auto ch = s.at("channelId").get<std::uint32_t>();
          if (ch >= impl_.channels.size()) {
            Status(1, "no channel " + std::to_string(ch));
            continue;
          }
          subscriptions_[sub] = ch;
        }
        impl_.UpdateWanted();
      } else if (op == "unsubscribe") {
        for (const auto& id : msg.at("subscriptionIds")) subscriptions_.erase(id.get<std::uint32_t>());
        impl_.UpdateWanted();
      } else if (op == "advertise") {
        for (const auto& c : msg.at("channels")) {
          const auto id = c.at("id").get<std::uint32_t>();
          const std::string topic = c.at("topic");
          const std::string encoding = c.at("encoding");
          const auto& remote = impl_.remote_inputs;
          const auto r = std::find_if(remote.begin(), remote.end(), [&](const auto& x) { return x.topic == topic; });
          if (topic == "/runtime/mode_command") {
            if (encoding != "json") {
              Status(2, "/runtime/mode_command takes json, not " + encoding);
            } else {
              client_channels_[id] = kModeCommand;
            }
          } else if (r != remote.end()) {
            const std::string schema = c.value("schemaName", r->ros_type);
            if (encoding != "cdr" || schema != r->ros_type) {
              Status(2, fmt::format("{} ({}) takes cdr of {}, not {} of {}", topic, r->port, r->ros_type, encoding,
                                    schema));
            } else {
              client_channels_[id] = static_cast<std::size_t>(r - remote.begin());
            }
          } else {
            std::vector<std::string> takes{"/runtime/mode_command"};
            for (const auto& x : remote) takes.push_back(x.topic);
            Status(1, topic + " takes no client messages here (these do: " + fmt::format("{}", fmt::join(takes, ", ")) +
                          "; an input takes them when the manifest marks it \"remote_input\": true)");
          }
        }
      } else if (op == "unadvertise") {
        for (const auto& id : msg.at("channelIds")) client_channels_.erase(id.get<std::uint32_t>());
      } else {
        Status(1, "unsupported op \"" + op + "\"");
      }
    } catch (const std::exception& e) {
      Status(2, "bad " + op + " message: " + e.what());
    }
  }

  void OnBinary(std::string_view data) {
    if (data.size() < 5 || static_cast<std::uint8_t>(data[0]) != 0x01) return Status(2, "unknown binary message");
    std::uint32_t channel = 0;
    for (int i = 0; i < 4; ++i)
      channel |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(data[1 + i])) << (8 * i);
    const auto target = client_channels_.find(channel);
    if (target == client_channels_.end())
      return Status(2, "client channel " + std::to_string(channel) + " not advertised");
    if (target->second != kModeCommand) {
      const std::string why = impl_.Deliver(target->second, data.substr(5));
      if (!why.empty()) Status(2, why);
      return;
    }
    const json msg = json::parse(data.substr(5), nullptr, false);
    if (!msg.is_object() || !msg.contains("mode") || !msg["mode"].is_string())
      return Status(2, "a ModeCommand is {\"mode\": \"<name>\"}");
    const std::uint64_t id = impl_.sources.modes->Submit(msg["mode"].get<std::string>());
    Status(0, "mode " + msg["mode"].get<std::string>() + " requested (request_id " + std::to_string(id) + ")");
  }

  void SendText(std::string message) {
    Out o;
    o.text = true;
    o.text_data = std::move(message);
    Queue(std::move(o));
  }

  void Queue(Out o) {
    if (closed_) return;
    out_.push_back(std::move(o));
    if (!writing_) Write();
  }

  void Write() {
    if (out_.empty() || closed_) {
      writing_ = false;
      return;
    }
    writing_ = true;
    Out& o = out_.front();
    ws_.text(o.text);
    auto done = [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      if (ec) return self->Close();
      Out& sent = self->out_.front();
      if (!sent.text) {
        --self->data_frames_;
        self->data_bytes_ -= sent.payload->size();
        ++self->stats_.sent;
      }
      self->stats_.bytes += n;
      self->out_.pop_front();
      self->Write();
    };
    if (o.text) {
      ws_.async_write(asio::buffer(o.text_data), std::move(done));
    } else {
      const std::array<asio::const_buffer, 2> buffers{asio::buffer(o.head), asio::buffer(*o.payload)};
      ws_.async_write(buffers, std::move(done));
    }
  }

  Impl& impl_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer in_;
  std::deque<Out> out_;
  bool writing_ = false;
  bool closed_ = false;
  std::size_t data_frames_ = 0;
  std::size_t data_bytes_ = 0;
  std::map<std::uint32_t, std::uint32_t> subscriptions_;  // subscription id -> channel id
  static constexpr std::size_t kModeCommand = static_cast<std::size_t>(-1);
  std::map<std::uint32_t, std::size_t> client_channels_;  // client channel id -> remote input (or kModeCommand)
  ClientStats stats_;
};

// An open image stream (multipart/x-mixed-replace): the latest frame whenever the last one was
// written; frames made while one is in flight are skipped (counted as dropped).
class LiveView::Impl::MjpegSession : public std::enable_shared_from_this<MjpegSession> {
 public:
  MjpegSession(Impl& impl, tcp::socket socket, std::uint32_t channel, std::uint64_t id)
      : impl_(impl), socket_(std::move(socket)), channel_(channel) {
    stats_.id = id;
    stats_.kind = "mjpeg";
    stats_.remote = Remote(socket_);
    stats_.connected_ns = SteadyNs();
    stats_.subscriptions = 1;
  }
  void Start() {
    head_ =
        "HTTP/1.1 200 OK\r\nServer: rsoi\r\nCache-Control: no-cache, no-store\r\nConnection: close\r\n"
        "Content-Type: multipart/x-mixed-replace; boundary=rsoiframe\r\n\r\n";
    writing_ = true;
    asio::async_write(socket_, asio::buffer(head_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->Close();
      self->writing_ = false;
      self->Next();
    });
    // A read that only ends when the browser goes away.
    socket_.async_read_some(asio::buffer(sink_),
                            [self = shared_from_this()](beast::error_code, std::size_t) { self->Close(); });
  }
  std::uint32_t channel() const { return channel_; }
  void Offer() {
    if (writing_) {
      ++stats_.dropped;
      return;
    }
    Next();
  }
  void Close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    socket_.close(ec);
    stats_.closed_ns = SteadyNs();
    impl_.Forget(this);
  }
  ClientStats stats() const { return stats_; }

 private:
  void Next() {
    const Channel& c = impl_.channels[channel_];
    if (closed_ || !c.jpeg || c.jpeg_seq == sent_seq_) return;
    frame_ = c.jpeg;
    sent_seq_ = c.jpeg_seq;
    part_head_ = fmt::format("--rsoiframe\r\nContent-Type: image/jpeg\r\nContent-Length: {}\r\n\r\n", frame_->size());
    writing_ = true;
    const std::array<asio::const_buffer, 3> buffers{asio::buffer(part_head_), asio::buffer(*frame_),
                                                    asio::buffer(std::string_view("\r\n"))};
    asio::async_write(socket_, buffers, [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      if (ec) return self->Close();
      self->writing_ = false;
      ++self->stats_.sent;
      self->stats_.bytes += n;
      self->Next();
    });
  }

  Impl& impl_;
  tcp::socket socket_;
  std::uint32_t channel_;
  std::string head_;
  std::string part_head_;
  std::shared_ptr<const std::string> frame_;
  std::uint64_t sent_seq_ = 0;
  std::array<char, 256> sink_{};
  bool writing_ = false;
  bool closed_ = false;
  ClientStats stats_;
};

// One HTTP connection: requests until it upgrades to a WebSocket, becomes an image stream or ends.
class LiveView::Impl::HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(Impl& impl, tcp::socket socket) : impl_(impl), stream_(std::move(socket)) {}
  void Read() {
    req_ = {};
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, req_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return;
      self->OnRequest();
    });
  }

 private:
  void OnRequest() {
    const std::string target(req_.target());
    const bool stream = websocket::is_upgrade(req_) || PathOf(target).starts_with("/stream/");
    if (stream && impl_.ws_sessions.size() + impl_.mjpeg_sessions.size() >= kMaxClients) {
      ++impl_.refused;
      return Respond(Error(http::status::service_unavailable,
                           fmt::format("{} clients are connected, the most the live view takes", kMaxClients)));
    }
    if (websocket::is_upgrade(req_)) {
      const std::string protocols(req_[http::field::sec_websocket_protocol]);
      if (protocols.find(kSubprotocol) == std::string::npos || !impl_.Authorized(req_)) {
        ++impl_.refused;
        const bool bad_token = protocols.find(kSubprotocol) != std::string::npos;
        Respond(Error(bad_token ? http::status::unauthorized : http::status::bad_request,
                      bad_token ? "a token is required (?token=...)"
                                : "expected the WebSocket subprotocol foxglove.websocket.v1"));
        return;
      }
      stream_.expires_never();
      auto s = std::make_shared<WsSession>(impl_, stream_.release_socket(), impl_.next_client_id++);
      ++impl_.clients_total;
      impl_.ws_sessions.push_back(s);
      s->Start(std::move(req_));
      return;
    }
    const std::string_view path = PathOf(target);
    if (path.starts_with("/stream/") && path.ends_with(".mjpeg")) {
      if (!impl_.Authorized(req_)) {
        ++impl_.refused;
        return Respond(Error(http::status::unauthorized, "a token is required (?token=...)"));
      }
      const std::string id(path.substr(8, path.size() - 8 - 6));
      std::uint32_t channel = 0;
      try {
        channel = static_cast<std::uint32_t>(std::stoul(id));
      } catch (const std::exception&) {
        channel = static_cast<std::uint32_t>(impl_.channels.size());
      }
      if (channel >= impl_.channels.size() || !impl_.channels[channel].image)
        return Respond(Error(http::status::not_found, "no image channel " + id));
      stream_.expires_never();
      auto s = std::make_shared<MjpegSession>(impl_, stream_.release_socket(), channel, impl_.next_client_id++);
      ++impl_.clients_total;
      impl_.mjpeg_sessions.push_back(s);
      ++impl_.channels[channel].mjpeg_viewers;
      impl_.UpdateWanted();
      s->Start();
      return;
    }
    Respond(impl_.Handle(req_));
  }

  http::response<http::string_body> Error(http::status status, const std::string& message) {
    http::response<http::string_body> res{status, req_.version()};
    res.set(http::field::content_type, "application/json");
    res.body() = json{{"error", message}}.dump();
    res.prepare_payload();
    return res;
  }

  void Respond(http::response<http::string_body> res) {
    res.set(http::field::server, "rsoi");
    res.keep_alive(req_.keep_alive());
    res.prepare_payload();
    auto sp = std::make_shared<http::response<http::string_body>>(std::move(res));
    http::async_write(stream_, *sp, [self = shared_from_this(), sp](beast::error_code ec, std::size_t) {
      if (ec || sp->need_eof()) {
        beast::error_code ignored;
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        return;
      }
      self->Read();
    });
  }

  Impl& impl_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> req_;
};

void LiveView::Impl::BuildChannels() {
  const Manifest& m = sources.validated->manifest;
  const TimeNs min_period =
      options.scalar_rate_hz > 0 ? static_cast<TimeNs>(std::llround(1e9 / options.scalar_rate_hz)) : 0;
  auto add = [&](const std::string& port_name, const std::string& topic, OutputPortBase& out, bool always) {
    const TypeOps* type = PortAccess::DeclaredType(out);
    if (type == nullptr) return;
    const ros2::Mapping* mapping = ros2::FindMapping(type->name, type->version);
    if (mapping == nullptr && type->description == nullptr) {
      spdlog::warn("live view: not showing {}: {} has neither a ROS 2 mapping nor a field list", port_name,
                   FullTypeName(type->name, type->version));
      return;
    }
    TapInfo t;
    t.port = port_name;
    t.topic = topic;
    t.type = type;
    t.mapping = mapping;
    t.always = always;
    const std::string_view name = type->name;
    t.image = name == msg::Image::kTypeName         ? ImageKind::kImage
              : name == msg::StereoImage::kTypeName ? ImageKind::kStereo
                                                    : ImageKind::kNone;
    // Images at their own rate (a ring of 3); anything else decimated, a ring of 64.
    t.tap = std::make_unique<LiveTap>(*type, t.image == ImageKind::kNone ? 64 : 3,
                                      t.image == ImageKind::kNone && !always ? min_period : 0);
    const std::size_t tap_index = taps.size();
    const std::size_t parts = mapping ? mapping->parts.size() : 1;
    for (std::size_t part = 0; part < parts; ++part) {
      Channel c;
      c.id = static_cast<std::uint32_t>(channels.size());
      c.tap = tap_index;
      c.part = part;
      if (mapping) {
        const ros2::Part& p = mapping->parts[part];
        c.topic = topic + std::string(p.suffix);
        c.encoding = "cdr";
        c.schema_name = std::string(p.type);
        c.schema_encoding = "ros2msg";
        c.schema = ros2::MsgSchema(p.type);
      } else {
        c.topic = topic;
        c.encoding = "json";
        c.schema_name = FullTypeName(type->name, type->version);
        c.schema_encoding = "jsonschema";
        c.schema = json{{"title", c.schema_name}, {"type", "object"}}.dump();
      }
      c.image = t.image != ImageKind::kNone && (mapping == nullptr || c.schema_name == "sensor_msgs/msg/Image");
      t.channels.push_back(c.id);
      channels.push_back(std::move(c));
    }
    PortAccess::AddWriter(out, t.tap.get());
    taps.push_back(std::move(t));
  };
  // Every output port of this process, connected or not (a camera nobody reads is still worth
  // watching), in manifest order.
  for (const auto& inst : sources.local->list()) {
    for (const auto& port : inst->component().ports()) {
      auto* out = dynamic_cast<OutputPortBase*>(port.get());
      if (out == nullptr) continue;
      const std::string name(port->name());
      add(inst->id() + "." + name, RosTopicName(inst->id(), name), *out, false);
    }
  }
  add("runtime.mode_ack", "/runtime/mode_ack", sources.modes->ports().mode_ack, true);

  // Inputs the manifest lets clients write: a `latest` channel of their own, bound to the port.
  json remote = json::array();
  for (const auto& inst : sources.local->list()) {
    for (const auto& name : m.instances[inst->index()].remote_inputs) {
      auto* in = dynamic_cast<InputPortBase*>(inst->component().FindPort(name));
      const TypeOps* type = in ? PortAccess::DeclaredType(*in) : nullptr;
      const ros2::Mapping* mapping = type ? ros2::FindMapping(type->name, type->version) : nullptr;
      if (mapping == nullptr) continue;  // refused by validation
      RemoteInput r;
      r.port = inst->id() + "." + name;
      r.topic = RosTopicName(inst->id(), name);
      r.ros_type = std::string(mapping->parts[0].type);
      r.type = type;
      r.mapping = mapping;
      r.channel = std::make_unique<IntraChannel>(*type, Policy::kLatest, 1, false);
      r.value = type->create();
      PortAccess::BindReader(*in, r.channel.get(), 0);
      remote.push_back({{"port", r.port}, {"topic", r.topic}, {"ros_type", r.ros_type}});
      remote_inputs.push_back(std::move(r));
    }
  }

  json list = json::array();
  json page_channels = json::array();
  for (const auto& c : channels) {
    const TapInfo& t = taps[c.tap];
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
    page_channels.push_back({{"id", c.id},
                             {"topic", c.topic},
                             {"port", t.port},
                             {"type", FullTypeName(t.type->name, t.type->version)},
                             {"ros_type", c.encoding == "cdr" ? c.schema_name : ""},
                             {"image", c.image},
                             {"plottable", t.image == ImageKind::kNone && t.type->description != nullptr}});
  }
  advertise = {{"op", "advertise"}, {"channels", list}};
  json modes = json::array();
  for (const auto& [name, members] : m.modes.sets) modes.push_back(name);
  info = {{"name", m.name},
          {"manifest", m.file},
          {"description", m.description},
          {"clock", m.clock == ClockKind::kSim ? "sim" : "real"},
          {"process", sources.process},
          {"modes", modes},
          {"start_mode", sources.validated->start_mode},
          {"channels", page_channels},
          {"remote_inputs", remote},
          {"token_required", !options.token.empty()},
          {"graph", !sources.graph_svg.empty()}};
}

void LiveView::Impl::UpdateWanted() {
  const std::int64_t now = SteadyNs();
  for (auto& t : taps) {
    bool wanted = t.always || t.plot_until_ns > now;
    for (const std::uint32_t c : t.channels) {
      wanted = wanted || channels[c].mjpeg_viewers > 0;
      for (const auto& s : ws_sessions) wanted = wanted || s->Subscribed(c);
    }
    t.tap->set_wanted(wanted);
  }
}

bool LiveView::Impl::Authorized(const http::request<http::string_body>& req) const {
  if (options.token.empty()) return true;
  const std::string target(req.target());
  const std::string query = QueryValue(target, "token");
  if (!query.empty() && ConstantTimeEqual(query, options.token)) return true;
  const std::string auth(req[http::field::authorization]);
  return auth.starts_with("Bearer ") && ConstantTimeEqual(std::string_view(auth).substr(7), options.token);
}

void LiveView::Impl::Drain(TapInfo& t) {
  const std::int64_t now_ns = SteadyNs();
  const bool plot = t.plot_until_ns > now_ns;
  for (int n = 0; n < 64; ++n) {
    const bool took = t.tap->Take([&](void* value, TimeNs time) {
      const auto log_time = static_cast<std::uint64_t>(time < 0 ? 0 : time);
      for (const std::uint32_t cid : t.channels) {
        Channel& c = channels[cid];
        bool any = false;
        for (const auto& s : ws_sessions) any = any || s->Subscribed(cid);
        if (any) {
          auto buf = std::make_shared<std::vector<std::uint8_t>>();
          if (t.mapping) {
            ros2::CdrWriter w(*buf);
            t.mapping->encode(value, c.part, 0, w);
          } else {
            text.clear();
            msg::AppendJson(*t.type, value, text);
            buf->assign(text.begin(), text.end());
          }
          const std::shared_ptr<const std::vector<std::uint8_t>> frame = std::move(buf);
          for (const auto& s : ws_sessions) s->Offer(cid, log_time, frame);
        }
        if (c.image && c.mjpeg_viewers > 0) {
          const msg::Image* img = nullptr;
          if (t.image == ImageKind::kImage) img = static_cast<const msg::Image*>(value);
          if (t.image == ImageKind::kStereo) {
            const auto* st = static_cast<const msg::StereoImage*>(value);
            img = c.part == 0 ? &st->left : &st->right;
          }
          if (img != nullptr && !img->empty()) {
            std::string jpeg;
            bool encoded = false;
            try {
              encoded = EncodeJpeg(*img, 80, jpeg);
            } catch (const std::exception& e) {
              if (!c.jpeg_warned) spdlog::warn("live view: {} not shown: {}", c.topic, e.what());
              c.jpeg_warned = true;
            }
            if (encoded) {
              c.jpeg = std::make_shared<const std::string>(std::move(jpeg));
              ++c.jpeg_seq;
            }
          }
        }
      }
      if ((plot || t.always) && t.type->description != nullptr) {
        text.clear();
        text += fmt::format(R"({{"t":{:.6f},"v":)", ToSeconds(time));
        msg::AppendJson(*t.type, value, text);
        text += '}';
        if (t.always) {
          acks.push_back(text);
          if (acks.size() > kAcksKept) acks.pop_front();
        }
        if (plot) {
          t.plot.emplace_back(++t.plot_seq, text);
          if (t.plot.size() > kPlotSamples) t.plot.pop_front();
        }
      }
    });
    if (!took) break;
  }
  for (const std::uint32_t cid : t.channels) {
    if (!channels[cid].image || channels[cid].mjpeg_viewers == 0) continue;
    for (const auto& s : mjpeg_sessions) {
      if (s->channel() == cid) s->Offer();
    }
  }
}

void LiveView::Impl::Poll() {
  for (auto& t : taps) {
    if (t.tap->wanted()) Drain(t);
  }
  // Plots nobody asked for lately stop being watched.
  const std::int64_t now = SteadyNs();
  for (auto& t : taps) {
    if (t.plot_until_ns != 0 && t.plot_until_ns <= now) {
      t.plot_until_ns = 0;
      t.plot.clear();
      UpdateWanted();
    }
  }
  if (stopped.load()) return;
  timer.expires_after(kPollPeriod);
  timer.async_wait([this](beast::error_code ec) {
    if (!ec) Poll();
  });
}

json LiveView::Impl::State() {
  json j;
  const TimeNs now = sources.now->load(std::memory_order_relaxed);
  j["now_s"] = ToSeconds(now);
  j["wall_s"] = static_cast<double>(SteadyNs() - t0_ns) * 1e-9;
  j["mode"] = sources.modes->LiveMode();
  j["instances"] = InstancesSummary(*sources.validated, *sources.local, /*live=*/true);
  j["connections"] = sources.wiring->ConnectionsSummary();
  json ack_list = json::array();
  for (const auto& a : acks) ack_list.push_back(json::parse(a));
  j["mode_acks"] = ack_list;
  json clients = json::array();
  for (const auto& s : ws_sessions) clients.push_back(s->stats().ToJson(t0_ns));
  for (const auto& s : mjpeg_sessions) clients.push_back(s->stats().ToJson(t0_ns));
  std::uint64_t tap_drops = 0;
  for (const auto& t : taps) tap_drops += t.tap->dropped();
  j["server"] = {{"clients", clients}, {"clients_total", clients_total}, {"tap_drops", tap_drops}};
  return j;
}

http::response<http::string_body> LiveView::Impl::Handle(const http::request<http::string_body>& req) {
  const std::string target(req.target());
  const std::string_view path = PathOf(target);
  http::response<http::string_body> res{http::status::ok, req.version()};
  auto reply = [&](http::status status, std::string_view type, std::string body) {
    res.result(status);
    res.set(http::field::content_type, std::string(type));
    res.set(http::field::cache_control, "no-cache");
    res.body() = std::move(body);
    return res;
  };
  auto error = [&](http::status status, const std::string& message) {
    return reply(status, "application/json", json{{"error", message}}.dump());
  };
  if (req.method() == http::verb::get || req.method() == http::verb::head) {
    if (path == "/" || path == "/index.html")
      return reply(http::status::ok, "text/html; charset=utf-8", std::string(web::kIndexHtml));
    if (path == "/app.js") return reply(http::status::ok, "text/javascript; charset=utf-8", std::string(web::kAppJs));
    if (path == "/style.css") return reply(http::status::ok, "text/css; charset=utf-8", std::string(web::kStyleCss));
    if (path == "/graph.svg") {
      if (sources.graph_svg.empty()) return error(http::status::not_found, "no graph: Graphviz `dot` was not found");
      return reply(http::status::ok, "image/svg+xml", sources.graph_svg);
    }
    if (path.starts_with("/api/") && !Authorized(req)) {
      ++refused;
      return error(http::status::unauthorized, "a token is required (?token=...)");
    }
    if (path == "/api/info") return reply(http::status::ok, "application/json", info.dump());
    if (path == "/api/state") return reply(http::status::ok, "application/json", State().dump());
    if (path == "/api/samples") {
      std::uint32_t channel = 0;
      std::uint64_t after = 0;
      try {
        channel = static_cast<std::uint32_t>(std::stoul(QueryValue(target, "channel")));
        const std::string a = QueryValue(target, "after");
        after = a.empty() ? 0 : std::stoull(a);
      } catch (const std::exception&) {
        return error(http::status::bad_request, "expected /api/samples?channel=<id>[&after=<seq>]");
      }
      if (channel >= channels.size()) return error(http::status::not_found, "no channel " + std::to_string(channel));
      TapInfo& t = taps[channels[channel].tap];
      const bool was = t.plot_until_ns > SteadyNs();
      t.plot_until_ns = SteadyNs() + std::chrono::duration_cast<std::chrono::nanoseconds>(kPlotInterest).count();
      if (!was) UpdateWanted();
      std::string body = R"({"samples":[)";
      bool first = true;
      std::uint64_t last = after;
      for (const auto& [seq, sample] : t.plot) {
        if (seq <= after) continue;
        if (!first) body += ',';
        body += sample;
        first = false;
        last = seq;
      }
      body += fmt::format(R"(],"last":{}}})", last);
      return reply(http::status::ok, "application/json", std::move(body));
    }
    return error(http::status::not_found, "no such page: " + std::string(path));
  }
  if (req.method() == http::verb::post && path == "/api/mode") {
    if (!Authorized(req)) {
      ++refused;
      return error(http::status::unauthorized, "a token is required (?token=...)");
    }
    const json body = json::parse(req.body(), nullptr, false);
    if (!body.is_object() || !body.contains("mode") || !body["mode"].is_string())
      return error(http::status::bad_request, "expected {\"mode\": \"<name>\"}");
    const std::uint64_t id = sources.modes->Submit(body["mode"].get<std::string>());
    return reply(http::status::ok, "application/json", json{{"request_id", id}}.dump());
  }
  return error(http::status::method_not_allowed,
               "not allowed: " + std::string(req.method_string()) + " " + std::string(path));
}

std::string LiveView::Impl::Deliver(std::size_t i, std::string_view payload) {
  RemoteInput& r = remote_inputs[i];
  try {
    ros2::CdrReader reader(reinterpret_cast<const std::uint8_t*>(payload.data()), payload.size());
    r.mapping->decode(reader, 0, 0, r.value);
  } catch (const std::exception& e) {
    ++r.rejected;
    return r.topic + ": not a " + r.ros_type + " in CDR (" + e.what() + "); not delivered";
  }
  if (const std::string bad = msg::FirstNonFinite(*r.type, r.value); !bad.empty()) {
    ++r.rejected;
    return r.topic + ": " + bad + "; not delivered";
  }
  r.channel->Push(r.value, sources.now->load(std::memory_order_relaxed));
  ++r.received;
  return "";
}

void LiveView::Impl::Forget(const WsSession* s) {
  const auto it = std::find_if(ws_sessions.begin(), ws_sessions.end(), [&](const auto& p) { return p.get() == s; });
  if (it == ws_sessions.end()) return;
  closed_clients.push_back((*it)->stats());
  closed_clients.back().closed_ns = SteadyNs();
  ws_sessions.erase(it);
  UpdateWanted();
}

void LiveView::Impl::Forget(const MjpegSession* s) {
  const auto it =
      std::find_if(mjpeg_sessions.begin(), mjpeg_sessions.end(), [&](const auto& p) { return p.get() == s; });
  if (it == mjpeg_sessions.end()) return;
  closed_clients.push_back((*it)->stats());
  --channels[(*it)->channel()].mjpeg_viewers;
  mjpeg_sessions.erase(it);
  UpdateWanted();
}

void LiveView::Impl::Accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec || stopped.load()) return;
    std::make_shared<HttpSession>(*this, std::move(socket))->Read();
    Accept();
  });
}

json LiveView::Impl::SummaryNow() const {
  json clients = json::array();
  std::uint64_t dropped = 0;
  auto add = [&](const ClientStats& s) {
    clients.push_back(s.ToJson(t0_ns));
    dropped += s.dropped;
  };
  for (const auto& s : closed_clients) add(s);
  for (const auto& s : ws_sessions) add(s->stats());
  for (const auto& s : mjpeg_sessions) add(s->stats());
  std::uint64_t tap_drops = 0;
  for (const auto& t : taps) tap_drops += t.tap->dropped();
  return {
      {"url",
       fmt::format("http://{}:{}/",
                   options.address.find(':') != std::string::npos ? "[" + options.address + "]" : options.address,
                   bound_port)},
      {"channels", channels.size()},
      {"clients_total", clients_total},
      {"clients", clients},
      {"client_drops", dropped},
      {"tap_drops", tap_drops},
      {"refused", refused},
      {"remote_inputs", [&] {
         json list = json::array();
         for (const auto& r : remote_inputs)
           list.push_back({{"port", r.port}, {"topic", r.topic}, {"received", r.received}, {"rejected", r.rejected}});
         return list;
       }()}};
}

LiveView::LiveView(LiveSources sources, ServeOptions options)
    : impl_(std::make_unique<Impl>(std::move(sources), std::move(options))) {
  impl_->BuildChannels();
}

LiveView::~LiveView() { Stop(); }

void LiveView::Start() {
  Impl& d = *impl_;
  beast::error_code ec;
  const auto address = asio::ip::make_address(d.options.address, ec);
  const std::string where = d.options.address + ":" + std::to_string(d.options.port);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
  const tcp::endpoint endpoint(address, d.options.port);
  d.acceptor.open(endpoint.protocol(), ec);
  if (!ec) d.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) d.acceptor.bind(endpoint, ec);
  if (!ec) d.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + where + ": " + ec.message() +
                             (ec == asio::error::address_in_use ? " (choose another with --serve PORT)" : ""));
  }
  d.bound_port = d.acceptor.local_endpoint().port();
  d.UpdateWanted();
  d.Accept();
  d.Poll();
  d.started = true;
  d.thread = std::thread([&d] {
    // A handler that throws (a bad sample, a renderer) costs that request or frame, never the
    // server, let alone the deployment: log it and run on.
    for (;;) {
      try {
        d.ioc.run();
        return;
      } catch (const std::exception& e) {
        spdlog::error("live view: {}", e.what());
      }
    }
  });
}

void LiveView::Stop() {
  Impl& d = *impl_;
  if (!d.started.load() || d.stopped.exchange(true)) return;
  asio::post(d.ioc, [&d] {
    beast::error_code ec;
    d.acceptor.close(ec);
    d.timer.cancel();
    // One last drain, so a client sees the run's last samples, then every client is closed.
    for (auto& t : d.taps) {
      if (t.tap->wanted()) d.Drain(t);
    }
    for (const auto& s : std::vector(d.ws_sessions)) s->Close();
    for (const auto& s : std::vector(d.mjpeg_sessions)) s->Close();
    d.final_summary = d.SummaryNow();
    // Idle keep-alive connections would hold the loop for their 30 s timeout: the handlers of
    // the closed sockets get a moment to finish, then the loop stops (what is left is destroyed
    // with it).
    d.stop_timer.expires_after(std::chrono::milliseconds(200));
    d.stop_timer.async_wait([&d](beast::error_code) { d.ioc.stop(); });
  });
  d.thread.join();
}

std::string LiveView::url() const {
  const std::string& a = impl_->options.address;
  return fmt::format("http://{}:{}/", a.find(':') != std::string::npos ? "[" + a + "]" : a, impl_->bound_port);
}

std::uint16_t LiveView::port() const { return impl_->bound_port; }

json LiveView::Summary() const {
  Impl& d = *impl_;
  if (!d.final_summary.is_null()) return d.final_summary;
  if (d.started.load() && !d.stopped.load()) {  // the server thread's state, read on its thread
    std::promise<json> summary;
    std::future<json> result = summary.get_future();
    asio::post(d.ioc, [&] { summary.set_value(d.SummaryNow()); });
    return result.get();
  }
  return d.SummaryNow();
}

}  // namespace rsoi::framework
