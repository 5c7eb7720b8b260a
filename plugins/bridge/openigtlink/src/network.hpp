#pragma once
// The bridge's network thread: one poll() loop over the listening socket (server) or the one
// connection (client), every peer's non-blocking socket and a wake-up eventfd. It takes the
// tick's slots from the outgoing ring, packs them with libOpenIGTLink, and queues them per peer
// (bounded: a slow peer loses its oldest images first, then its oldest other messages, counted);
// it parses what peers send with size checks before any allocation and hands TRANSFORMs and
// mapped STRING commands to the tick through the incoming ring.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <igtlMessageHeader.h>

#include "slots.hpp"
#include "spsc_ring.hpp"
#include "wire.hpp"

namespace rsoi::igtl_bridge {

class Network {
 public:
  using LogFn = std::function<void(bool warning, const std::string&)>;
  Network(const Settings& settings, SpscRing<Outgoing>& out, SpscRing<Incoming>& in, Counters& counters, LogFn log);
  ~Network();
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;

  /// Binds and listens (server) and starts the thread. Throws std::runtime_error naming the
  /// address when the socket cannot be bound; a port in use is retried every reconnect_s.
  void Start();
  /// Sends what is queued for up to `flush_s`, then closes every socket and joins the thread.
  void Stop(double flush_s);
  /// Tick side: wakes the thread if it sleeps (one non-blocking write); never blocks.
  void Wake() {
    if (sleeping_.exchange(false, std::memory_order_acq_rel)) Notify();
  }
  /// The bound port (server; the real one when configured 0) or the configured one (client).
  int port() const { return bound_port_; }
  int peers() const { return peers_.load(std::memory_order_acquire); }
  /// True once the thread stopped on an exception; failure() says which (then stable).
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  const std::string& failure() const { return failure_; }
  /// Waits until `n` peers are connected or `timeout_s` passes; true if they are.
  bool WaitForPeers(int n, double timeout_s);

 private:
  enum class Type : std::uint8_t { kTransform, kImage, kPolyData, kPoint, kString, kStatus };
  struct Pending {
    Packed bytes;
    Type type;
  };
  struct Peer {
    int fd = -1;
    bool connecting = false;
    std::string name;
    std::deque<Pending> queue;
    std::size_t offset = 0;  // bytes of queue.front() already sent
    std::size_t images = 0;
    // receiving
    std::array<std::uint8_t, 58> header{};
    std::size_t header_got = 0;
    bool in_body = false;
    bool keep_body = false;
    std::uint64_t body_size = 0, body_got = 0;
    std::vector<std::uint8_t> body;
    igtl::MessageHeader::Pointer parsed;
    std::set<std::string> warned;  // one warning per kind of problem per peer
  };

  void Run();
  void Notify();
  bool Listen();  // false: the port is in use (retried); throws on other errors
  void Accept();
  void TryConnect();
  void FinishConnect(Peer& p);
  void Welcome(Peer& p);
  void DrainOutgoing();
  void Handle(const Outgoing& o);
  bool ImageRoom() const;
  void SendImage(Outgoing& o);
  void SendPendingImages();
  void Broadcast(const Packed& bytes, Type type, const std::string& device);
  void Enqueue(Peer& p, const Packed& bytes, Type type);
  bool Flush(Peer& p);  // false: the peer is gone
  bool Receive(Peer& p);
  bool Consume(Peer& p, const std::uint8_t* data, std::size_t n);
  bool OnHeader(Peer& p);
  void OnMessage(Peer& p);
  void Answer(Peer& p, const std::string& type, const std::string& device);
  void Close(Peer& p, const std::string& why, bool warning);
  void Warn(Peer* p, const std::string& kind, const std::string& message);
  void Count(Type t);

  const Settings& s_;
  SpscRing<Outgoing>& out_;
  SpscRing<Incoming>& in_;
  Counters& c_;
  LogFn log_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;
  std::atomic<int> bound_port_{0};
  std::vector<std::unique_ptr<Peer>> peers_list_;
  std::atomic<int> peers_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> sleeping_{false};
  std::atomic<bool> failed_{false};
  std::string failure_;
  double flush_s_ = 0.0;
  std::int64_t next_connect_ns_ = 0;
  std::thread thread_;
  std::mutex peers_mutex_;
  std::condition_variable peers_changed_;
  // The newest message of every (type, device), for new peers and GET_ queries.
  std::map<std::pair<std::string, std::string>, Packed> latest_;
  std::map<std::string, Packed> latest_of_type_;
  std::vector<Palpation> palpations_;
  // The newest image per image port that no peer had room for yet (sent when one has).
  std::map<std::uint8_t, Outgoing> pending_images_;
  std::uint32_t contacts_ = 0;
  std::set<std::string> warned_;  // one warning per kind of bad input from the tick
};

}  // namespace rsoi::igtl_bridge
