#include "serve/live_view.hpp"

#include <future>

#include "serve/live_view_impl.hpp"

namespace rsoi::framework {

using nlohmann::json;
using rsoi::detail::PortAccess;
using namespace live;  // NOLINT(google-build-using-namespace): the private helpers of the live view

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
      wanted = wanted || AnySubscribed(c);
    }
    t.tap->set_wanted(wanted);
  }
}

void LiveView::Impl::Drain(TapInfo& t) {
  const std::int64_t now_ns = SteadyNs();
  const bool plot = t.plot_until_ns > now_ns;
  for (int n = 0; n < 64; ++n) {
    const bool took = t.tap->Take([&](void* value, TimeNs time) {
      const auto log_time = static_cast<std::uint64_t>(time < 0 ? 0 : time);
      for (const std::uint32_t cid : t.channels) {
        Channel& c = channels[cid];
        if (AnySubscribed(cid)) {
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
          OfferFrame(cid, log_time, frame);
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
    OfferJpeg(cid);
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
  for (const auto& c : OpenClients()) clients.push_back(c.ToJson(t0_ns));
  std::uint64_t tap_drops = 0;
  for (const auto& t : taps) tap_drops += t.tap->dropped();
  j["server"] = {{"clients", clients}, {"clients_total", clients_total}, {"tap_drops", tap_drops}};
  return j;
}

std::string LiveView::Impl::Deliver(std::size_t i, std::string_view payload) {
  RemoteInput& r = remote_inputs[i];
  if (std::string why = DecodeClientSample(*r.mapping, *r.type, r.value, payload, r.topic, r.ros_type); !why.empty()) {
    ++r.rejected;
    return why;
  }
  r.channel->Push(r.value, sources.now->load(std::memory_order_relaxed));
  ++r.received;
  return "";
}

ClientHost LiveView::Impl::MakeClientHost() {
  ClientHost h;
  h.channels = channels.size();
  for (const auto& r : remote_inputs) h.remote.push_back({r.topic, r.port, r.ros_type});
  h.update_wanted = [this] { UpdateWanted(); };
  h.deliver = [this](std::size_t i, std::string_view payload) { return Deliver(i, payload); };
  h.submit_mode = [this](const std::string& mode) { return sources.modes->Submit(mode); };
  return h;
}

json LiveView::Impl::SummaryNow() const {
  json clients = json::array();
  std::uint64_t dropped = 0;
  auto add = [&](const ClientStats& s) {
    clients.push_back(s.ToJson(t0_ns));
    dropped += s.dropped;
  };
  for (const auto& s : closed_clients) add(s);
  for (const auto& s : OpenClients()) add(s);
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
    d.CloseClients();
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
