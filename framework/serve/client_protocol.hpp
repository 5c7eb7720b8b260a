#pragma once
/// @file
/// What a Foxglove WebSocket client of the live view sends, apart from the network: the JSON
/// text messages (subscribe, unsubscribe, advertise, unadvertise) and the binary clientPublish
/// frames, parsed, checked and applied to one client's subscriptions and advertised channels.
/// Beast does the WebSocket framing (sessions.cpp); this is everything after it, so that the fuzz
/// target (tests/fuzz/live_view_client_fuzz.cpp) runs the very code a session does.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "rsoi/ros2/mapping.hpp"
#include "rsoi/type.hpp"

namespace rsoi::framework::live {

/// Subscriptions and advertised channels one client may hold at once: each costs a map entry,
/// and a client may send one message after another.
inline constexpr std::size_t kMaxClientSubscriptions = 1024;
inline constexpr std::size_t kMaxClientChannels = 64;

/// What the protocol needs of the live view.
struct ClientHost {
  struct Remote {
    std::string topic;     ///< "/robot/target"
    std::string port;      ///< "robot.target"
    std::string ros_type;  ///< "geometry_msgs/msg/PoseStamped"
  };
  std::size_t channels = 0;                                           ///< server channel ids are 0 .. channels - 1
  std::vector<Remote> remote;                                         ///< the remote inputs, by index
  std::function<void()> update_wanted;                                ///< after (un)subscribing
  std::function<std::string(std::size_t, std::string_view)> deliver;  ///< CDR for remote input i: "" or why not
  std::function<std::uint64_t(const std::string&)> submit_mode;       ///< a ModeCommand: its request id
};

/// One client's side of the protocol. `status(level, message)` answers the client (0 info,
/// 1 warning, 2 error), as the protocol's status message.
class ClientProtocol {
 public:
  using StatusFn = std::function<void(int, const std::string&)>;
  ClientProtocol(const ClientHost& host, StatusFn status) : host_(host), status_(std::move(status)) {}

  void OnText(std::string_view data);
  void OnBinary(std::string_view data);

  /// Subscription id -> server channel id.
  const std::map<std::uint32_t, std::uint32_t>& subscriptions() const { return subscriptions_; }

 private:
  static constexpr std::size_t kModeCommand = static_cast<std::size_t>(-1);
  const ClientHost& host_;
  StatusFn status_;
  std::map<std::uint32_t, std::uint32_t> subscriptions_;  // subscription id -> channel id
  std::map<std::uint32_t, std::size_t> client_channels_;  // client channel id -> remote input (or kModeCommand)
};

/// A clientPublish payload for a remote input: CDR of its ROS 2 type decoded into `value` (of
/// `type`), then checked finite and within the received-sample limits. "" when `value` may be
/// delivered, else why not ("/robot/target: Pose.position[0] is NaN; not delivered").
std::string DecodeClientSample(const ros2::Mapping& mapping, const TypeOps& type, void* value, std::string_view payload,
                               const std::string& topic, const std::string& ros_type);

}  // namespace rsoi::framework::live
