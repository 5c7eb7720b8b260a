#include "serve/client_protocol.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "rsoi/msg/inspect.hpp"
#include "transport/received_limits.hpp"

namespace rsoi::framework::live {

using nlohmann::json;

void ClientProtocol::OnText(std::string_view data) {
  const json msg = json::parse(data, nullptr, false);
  if (!msg.is_object() || !msg.contains("op") || !msg["op"].is_string()) {
    return status_(2, "expected a JSON object with an \"op\"");
  }
  const std::string op = msg["op"];
  try {
    if (op == "subscribe") {
      for (const auto& s : msg.at("subscriptions")) {
        const auto sub = s.at("id").get<std::uint32_t>();
        const auto ch = s.at("channelId").get<std::uint32_t>();
        if (ch >= host_.channels) {
          status_(1, "no channel " + std::to_string(ch));
          continue;
        }
        if (subscriptions_.size() >= kMaxClientSubscriptions && subscriptions_.count(sub) == 0) {
          status_(2, fmt::format("subscription {} refused: a client holds at most {} subscriptions "
                                 "(kMaxClientSubscriptions in framework/serve/client_protocol.hpp)",
                                 sub, kMaxClientSubscriptions));
          continue;
        }
        subscriptions_[sub] = ch;
      }
      host_.update_wanted();
    } else if (op == "unsubscribe") {
      for (const auto& id : msg.at("subscriptionIds")) subscriptions_.erase(id.get<std::uint32_t>());
      host_.update_wanted();
    } else if (op == "advertise") {
      for (const auto& c : msg.at("channels")) {
        const auto id = c.at("id").get<std::uint32_t>();
        const std::string topic = c.at("topic");
        const std::string encoding = c.at("encoding");
        if (client_channels_.size() >= kMaxClientChannels && client_channels_.count(id) == 0) {
          status_(2, fmt::format("channel {} refused: a client advertises at most {} channels "
                                 "(kMaxClientChannels in framework/serve/client_protocol.hpp)",
                                 id, kMaxClientChannels));
          continue;
        }
        const auto& remote = host_.remote;
        const auto r = std::find_if(remote.begin(), remote.end(), [&](const auto& x) { return x.topic == topic; });
        if (topic == "/runtime/mode_command") {
          if (encoding != "json") {
            status_(2, "/runtime/mode_command takes json, not " + encoding);
          } else {
            client_channels_[id] = kModeCommand;
          }
        } else if (r != remote.end()) {
          const std::string schema = c.value("schemaName", r->ros_type);
          if (encoding != "cdr" || schema != r->ros_type) {
            status_(
                2, fmt::format("{} ({}) takes cdr of {}, not {} of {}", topic, r->port, r->ros_type, encoding, schema));
          } else {
            client_channels_[id] = static_cast<std::size_t>(r - remote.begin());
          }
        } else {
          std::vector<std::string> takes{"/runtime/mode_command"};
          for (const auto& x : remote) takes.push_back(x.topic);
          status_(1, topic + " takes no client messages here (these do: " + fmt::format("{}", fmt::join(takes, ", ")) +
                         "; an input takes them when the manifest marks it \"remote_input\": true)");
        }
      }
    } else if (op == "unadvertise") {
      for (const auto& id : msg.at("channelIds")) client_channels_.erase(id.get<std::uint32_t>());
    } else {
      status_(1, "unsupported op \"" + op + "\"");
    }
  } catch (const std::exception& e) {
    status_(2, "bad " + op + " message: " + e.what());
  }
}

void ClientProtocol::OnBinary(std::string_view data) {
  if (data.size() < 5 || static_cast<std::uint8_t>(data[0]) != 0x01) return status_(2, "unknown binary message");
  std::uint32_t channel = 0;
  for (int i = 0; i < 4; ++i) channel |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(data[1 + i])) << (8 * i);
  const auto target = client_channels_.find(channel);
  if (target == client_channels_.end())
    return status_(2, "client channel " + std::to_string(channel) + " not advertised");
  if (target->second != kModeCommand) {
    const std::string why = host_.deliver(target->second, data.substr(5));
    if (!why.empty()) status_(2, why);
    return;
  }
  const json msg = json::parse(data.substr(5), nullptr, false);
  if (!msg.is_object() || !msg.contains("mode") || !msg["mode"].is_string())
    return status_(2, "a ModeCommand is {\"mode\": \"<name>\"}");
  const std::string mode = msg["mode"].get<std::string>();
  const std::uint64_t id = host_.submit_mode(mode);
  status_(0, "mode " + mode + " requested (request_id " + std::to_string(id) + ")");
}

std::string DecodeClientSample(const ros2::Mapping& mapping, const TypeOps& type, void* value, std::string_view payload,
                               const std::string& topic, const std::string& ros_type) {
  try {
    ros2::CdrReader reader(reinterpret_cast<const std::uint8_t*>(payload.data()), payload.size());
    mapping.decode(reader, 0, 0, value);
  } catch (const std::exception& e) {
    return topic + ": not a " + ros_type + " in CDR (" + e.what() + "); not delivered";
  }
  if (const std::string bad = msg::FirstNonFinite(type, value); !bad.empty())
    return topic + ": " + bad + "; not delivered";
  if (const std::string bad = ReceivedSampleProblem(type, value); !bad.empty()) {
    return topic + ": " + bad + "; not delivered";
  }
  return "";
}

}  // namespace rsoi::framework::live
