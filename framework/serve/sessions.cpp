#include "serve/live_view_impl.hpp"

namespace rsoi::framework {

using nlohmann::json;
using namespace live;  // NOLINT(google-build-using-namespace): the private helpers of the live view

class LiveView::Impl::WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(Impl& impl, tcp::socket socket, std::uint64_t id)
      : impl_(impl),
        ws_(std::move(socket)),
        host_(impl.MakeClientHost()),
        protocol_(host_, [this](int level, const std::string& message) { Status(level, message); }) {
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
    for (const auto& [sub, ch] : protocol_.subscriptions()) {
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
    const auto& subs = protocol_.subscriptions();
    return std::any_of(subs.begin(), subs.end(), [&](const auto& s) { return s.second == channel; });
  }
  void Close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
    stats_.closed_ns = SteadyNs();
    stats_.subscriptions = protocol_.subscriptions().size();
    impl_.Forget(this);
  }
  ClientStats stats() const {
    ClientStats s = stats_;
    s.subscriptions = protocol_.subscriptions().size();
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
      protocol_.OnBinary(data);
    } else {
      protocol_.OnText(data);
    }
    in_.consume(in_.size());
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
  ClientHost host_;
  ClientProtocol protocol_;  // subscriptions and advertised channels (client_protocol.hpp)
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

bool LiveView::Impl::Authorized(const http::request<http::string_body>& req) const {
  if (options.token.empty()) return true;
  const std::string target(req.target());
  const std::string query = QueryValue(target, "token");
  if (!query.empty() && ConstantTimeEqual(query, options.token)) return true;
  const std::string auth(req[http::field::authorization]);
  return auth.starts_with("Bearer ") && ConstantTimeEqual(std::string_view(auth).substr(7), options.token);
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

bool LiveView::Impl::AnySubscribed(std::uint32_t c) const {
  return std::any_of(ws_sessions.begin(), ws_sessions.end(), [&](const auto& s) { return s->Subscribed(c); });
}

void LiveView::Impl::OfferFrame(std::uint32_t c, std::uint64_t log_time,
                                const std::shared_ptr<const std::vector<std::uint8_t>>& frame) {
  for (const auto& s : ws_sessions) s->Offer(c, log_time, frame);
}

void LiveView::Impl::OfferJpeg(std::uint32_t c) {
  for (const auto& s : mjpeg_sessions) {
    if (s->channel() == c) s->Offer();
  }
}

std::vector<ClientStats> LiveView::Impl::OpenClients() const {
  std::vector<ClientStats> out;
  out.reserve(ws_sessions.size() + mjpeg_sessions.size());
  for (const auto& s : ws_sessions) out.push_back(s->stats());
  for (const auto& s : mjpeg_sessions) out.push_back(s->stats());
  return out;
}

void LiveView::Impl::CloseClients() {
  for (const auto& s : std::vector(ws_sessions)) s->Close();
  for (const auto& s : std::vector(mjpeg_sessions)) s->Close();
}

}  // namespace rsoi::framework
