#include "network.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include <igtl_header.h>

namespace rsoi::igtl_bridge {
namespace {

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void NonBlocking(int fd) {
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL, 0) | O_NONBLOCK);
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // a 48-byte TRANSFORM goes out now
}

std::string Address(const sockaddr_in& a) {
  char buf[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(ntohs(a.sin_port));
}

bool Resolve(const std::string& host, int port, sockaddr_in& out) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res) != 0 || res == nullptr) return false;
  std::memcpy(&out, res->ai_addr, sizeof out);
  freeaddrinfo(res);
  return true;
}

}  // namespace

Network::Network(const Settings& settings, SpscRing<Outgoing>& out, SpscRing<Incoming>& in, Counters& counters,
                 LogFn log)
    : s_(settings), out_(out), in_(in), c_(counters), log_(std::move(log)) {}

Network::~Network() { Stop(0.0); }

void Network::Start() {
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) throw std::runtime_error(std::string("eventfd: ") + std::strerror(errno));
  stop_ = false;
  bound_port_ = s_.port;
  if (s_.server && !Listen()) {
    Warn(nullptr, "busy",
         "port " + std::to_string(s_.port) + " on " + s_.host + " is in use: retrying every " +
             std::to_string(s_.reconnect_s) + " s");
    next_connect_ns_ = SteadyNs() + static_cast<std::int64_t>(s_.reconnect_s * 1e9);
  }
  thread_ = std::thread([this] {
    // Nothing may leave this thread (std::terminate would take the runtime down): the tick
    // sees failed() and turns it into the instance's error.
    try {
      Run();
    } catch (const std::exception& e) {
      failure_ = std::string("network thread stopped: ") + e.what();
      failed_.store(true, std::memory_order_release);
    } catch (...) {
      failure_ = "network thread stopped: unknown exception";
      failed_.store(true, std::memory_order_release);
    }
  });
}

bool Network::Listen() {
  sockaddr_in a{};
  const std::string where = s_.host + ":" + std::to_string(s_.port);
  if (!Resolve(s_.host, s_.port, a)) throw std::runtime_error("cannot resolve host " + s_.host);
  listen_fd_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int one = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(listen_fd_, 8) != 0) {
    const int err = errno;
    close(listen_fd_);
    listen_fd_ = -1;
    // A port another program holds may be freed: the bridge retries rather than failing the run.
    if (err == EADDRINUSE) return false;
    throw std::runtime_error("cannot listen on " + where + ": " + std::strerror(err));
  }
  NonBlocking(listen_fd_);
  socklen_t len = sizeof a;
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  bound_port_ = ntohs(a.sin_port);
  const bool loopback = (ntohl(a.sin_addr.s_addr) >> 24) == 127;
  log_(!loopback, "OpenIGTLink server listening on " + Address(a) +
                      (loopback ? ""
                                : " (not loopback: any host that reaches it may connect; OpenIGTLink has no "
                                  "authentication)"));
  return true;
}

void Network::Stop(double flush_s) {
  if (!thread_.joinable()) return;
  flush_s_ = flush_s;
  stop_ = true;
  Notify();
  thread_.join();
  for (auto& p : peers_list_) {
    if (p->fd >= 0) close(p->fd);
  }
  peers_list_.clear();
  peers_ = 0;
  if (listen_fd_ >= 0) close(listen_fd_);
  if (wake_fd_ >= 0) close(wake_fd_);
  listen_fd_ = wake_fd_ = -1;
}

void Network::Notify() {
  const std::uint64_t one = 1;
  [[maybe_unused]] const auto r = write(wake_fd_, &one, sizeof one);
}

bool Network::WaitForPeers(int n, double timeout_s) {
  std::unique_lock<std::mutex> lock(peers_mutex_);
  return peers_changed_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return peers() >= n; });
}

void Network::Run() {
  std::vector<pollfd> fds;
  while (true) {
    DrainOutgoing();
    if (stop_) break;
    if (!s_.server && peers_list_.empty() && SteadyNs() >= next_connect_ns_) TryConnect();
    if (s_.server && listen_fd_ < 0 && SteadyNs() >= next_connect_ns_) {
      try {
        if (!Listen()) next_connect_ns_ = SteadyNs() + static_cast<std::int64_t>(s_.reconnect_s * 1e9);
      } catch (const std::exception& e) {
        Warn(nullptr, "listen", e.what());
        next_connect_ns_ = SteadyNs() + static_cast<std::int64_t>(s_.reconnect_s * 1e9);
      }
    }
    fds.clear();
    fds.push_back({wake_fd_, POLLIN, 0});
    if (listen_fd_ >= 0) fds.push_back({listen_fd_, POLLIN, 0});
    const std::size_t first_peer = fds.size();
    for (auto& p : peers_list_) {
      const bool out = p->connecting || !p->queue.empty();
      fds.push_back({p->fd, static_cast<short>((p->connecting ? 0 : POLLIN) | (out ? POLLOUT : 0)), 0});
    }
    // Sleep only when the hand-off ring is empty; otherwise just look at the sockets and go on
    // (a ring that never empties must not starve them).
    int timeout_ms = 0;
    if (out_.Front() == nullptr) {
      sleeping_.store(true, std::memory_order_release);
      timeout_ms = out_.Front() == nullptr ? (s_.server ? 200 : 50) : 0;  // a slot published meanwhile
    }
    poll(fds.data(), fds.size(), timeout_ms);
    sleeping_.store(false, std::memory_order_release);
    if (fds[0].revents & POLLIN) {
      std::uint64_t v;
      [[maybe_unused]] const auto r = read(wake_fd_, &v, sizeof v);
    }
    if (listen_fd_ >= 0 && (fds[1].revents & POLLIN)) Accept();
    for (std::size_t i = 0; i < peers_list_.size() && first_peer + i < fds.size(); ++i) {
      Peer& p = *peers_list_[i];
      const short ev = fds[first_peer + i].revents;
      if (p.fd < 0 || ev == 0) continue;
      if (p.connecting) {
        FinishConnect(p);
        continue;
      }
      if ((ev & (POLLIN | POLLHUP | POLLERR)) && !Receive(p)) continue;
      if ((ev & POLLOUT) && !Flush(p)) continue;
    }
    std::erase_if(peers_list_, [](const std::unique_ptr<Peer>& p) { return p->fd < 0; });
  }
  // Flush what is queued (the newest image included), for at most flush_s.
  for (auto& [device, pending] : pending_images_) {
    if (pending.pixels) SendImage(pending);
  }
  const std::int64_t until = SteadyNs() + static_cast<std::int64_t>(flush_s_ * 1e9);
  while (SteadyNs() < until) {
    bool pending = false;
    fds.clear();
    for (auto& p : peers_list_) {
      if (p->fd >= 0 && !p->connecting && !p->queue.empty()) {
        fds.push_back({p->fd, POLLOUT, 0});
        pending = true;
      }
    }
    if (!pending) break;
    poll(fds.data(), fds.size(), 10);
    for (auto& p : peers_list_) {
      if (p->fd >= 0 && !p->connecting && !p->queue.empty()) Flush(*p);
    }
  }
  // What a peer still had queued when flush_s ran out (a half-sent message included).
  for (auto& p : peers_list_) {
    for (const Pending& q : p->queue) ++(q.type == Type::kImage ? c_.unsent_images : c_.unsent_messages);
  }
}

void Network::Accept() {
  while (true) {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    const int fd = accept4(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len, SOCK_CLOEXEC);
    if (fd < 0) return;
    if (static_cast<int>(peers_list_.size()) >= s_.max_clients) {
      ++c_.clients_refused;
      Warn(nullptr, "refused",
           "refusing " + Address(a) + ": max_clients (" + std::to_string(s_.max_clients) + ") already connected");
      close(fd);
      continue;
    }
    NonBlocking(fd);
    auto p = std::make_unique<Peer>();
    p->fd = fd;
    p->name = Address(a);
    log_(false, "peer " + p->name + " connected");
    Welcome(*p);
    peers_list_.push_back(std::move(p));
  }
}

void Network::TryConnect() {
  next_connect_ns_ = SteadyNs() + static_cast<std::int64_t>(s_.reconnect_s * 1e9);
  sockaddr_in a{};
  if (!Resolve(s_.host, s_.port, a)) {
    Warn(nullptr, "resolve",
         "cannot resolve " + s_.host + " (retrying every " + std::to_string(s_.reconnect_s) + " s)");
    return;
  }
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  NonBlocking(fd);
  auto p = std::make_unique<Peer>();
  p->fd = fd;
  p->name = Address(a);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 && errno != EINPROGRESS) {
    Warn(nullptr, "connect", "cannot connect to " + p->name + ": " + std::strerror(errno) + " (retrying)");
    close(fd);
    return;
  }
  p->connecting = true;
  peers_list_.push_back(std::move(p));
}

void Network::FinishConnect(Peer& p) {
  int err = 0;
  socklen_t len = sizeof err;
  getsockopt(p.fd, SOL_SOCKET, SO_ERROR, &err, &len);
  if (err != 0) {
    Warn(nullptr, "connect", "cannot connect to " + p.name + ": " + std::strerror(err) + " (retrying)");
    close(p.fd);
    p.fd = -1;
    return;
  }
  p.connecting = false;
  log_(false, "connected to " + p.name);
  Welcome(p);
}

// A new peer gets the newest message of every device at once (Slicer's scene is complete on connect).
void Network::Welcome(Peer& p) {
  ++c_.clients_connected;
  {
    std::lock_guard<std::mutex> lock(peers_mutex_);
    ++peers_;
  }
  peers_changed_.notify_all();
  for (const auto& [key, bytes] : latest_) {
    const std::string& t = key.first;
    Enqueue(p, bytes,
            t == "TRANSFORM"  ? Type::kTransform
            : t == "IMAGE"    ? Type::kImage
            : t == "POLYDATA" ? Type::kPolyData
            : t == "POINT"    ? Type::kPoint
            : t == "STRING"   ? Type::kString
                              : Type::kStatus);
  }
}

void Network::Close(Peer& p, const std::string& why, bool warning) {
  if (p.fd < 0) return;
  close(p.fd);
  p.fd = -1;
  ++c_.clients_closed;
  {
    std::lock_guard<std::mutex> lock(peers_mutex_);
    --peers_;
  }
  peers_changed_.notify_all();
  if (warning) ++c_.warnings;
  log_(warning, "peer " + p.name + " " + why);
  if (!s_.server) next_connect_ns_ = SteadyNs() + static_cast<std::int64_t>(s_.reconnect_s * 1e9);
}

void Network::Warn(Peer* p, const std::string& kind, const std::string& message) {
  std::set<std::string>& warned = p ? p->warned : warned_;
  if (!warned.insert(kind).second) return;
  ++c_.warnings;
  log_(true,
       (p ? "peer " + p->name + ": " : std::string()) + message + " (further ones of this kind are only counted)");
}

}  // namespace rsoi::igtl_bridge
