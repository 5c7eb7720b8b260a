#include "serve/client_protocol.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

namespace rsoi::framework::live {
namespace {

struct Fixture {
  ClientHost host;
  std::vector<std::string> answers;
  std::vector<std::string> delivered;
  ClientProtocol client{
      host, [this](int level, const std::string& m) { answers.push_back(std::to_string(level) + " " + m); }};
  Fixture() {
    host.channels = 2;
    host.remote = {{"/robot/target", "robot.target", "geometry_msgs/msg/PoseStamped"}};
    host.update_wanted = [] {};
    host.deliver = [this](std::size_t i, std::string_view p) {
      delivered.push_back(std::to_string(i) + ":" + std::string(p));
      return std::string();
    };
    host.submit_mode = [](const std::string&) { return std::uint64_t{5}; };
  }
};

TEST(ClientProtocol, SubscribesAdvertisesAndPublishes) {
  Fixture f;
  f.client.OnText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":2,"channelId":9}]})");
  EXPECT_EQ(f.client.subscriptions(), (std::map<std::uint32_t, std::uint32_t>{{1, 1}}));
  f.client.OnText(R"({"op":"advertise","channels":[{"id":4,"topic":"/robot/target","encoding":"cdr"},)"
                  R"({"id":5,"topic":"/runtime/mode_command","encoding":"json"}]})");
  f.client.OnBinary(
      std::string("\x01\x04\x00\x00\x00"
                  "abc",
                  8));
  std::string mode("\x01\x05\x00\x00\x00", 5);
  mode += R"({"mode":"scan"})";  // appended, not operator+: GCC 12 reports a false -Warray-bounds
  f.client.OnBinary(mode);
  f.client.OnBinary(std::string("\x01\x06\x00\x00\x00", 5));
  f.client.OnText("[1]");
  EXPECT_EQ(f.delivered, (std::vector<std::string>{"0:abc"}));
  EXPECT_EQ(f.answers,
            (std::vector<std::string>{"1 no channel 9", "0 mode scan requested (request_id 5)",
                                      "2 client channel 6 not advertised", "2 expected a JSON object with an \"op\""}));
}

TEST(ClientProtocol, HoldsAtMostTheSubscriptionsAndChannelsOfTheLimits) {
  Fixture f;
  std::string subs;
  for (std::size_t i = 0; i <= kMaxClientSubscriptions; ++i) {
    subs += fmt::format("{}{{\"id\":{},\"channelId\":0}}", i ? "," : "", i);
  }
  f.client.OnText(R"({"op":"subscribe","subscriptions":[)" + subs + "]}");
  EXPECT_EQ(f.client.subscriptions().size(), kMaxClientSubscriptions);
  EXPECT_EQ(f.answers,
            (std::vector<std::string>{"2 subscription 1024 refused: a client holds at most 1024 subscriptions "
                                      "(kMaxClientSubscriptions in framework/serve/client_protocol.hpp)"}));
  f.answers.clear();
  std::string channels;
  for (std::size_t i = 0; i <= kMaxClientChannels; ++i) {
    channels +=
        fmt::format("{}{{\"id\":{},\"topic\":\"/runtime/mode_command\",\"encoding\":\"json\"}}", i ? "," : "", i);
  }
  f.client.OnText(R"({"op":"advertise","channels":[)" + channels + "]}");
  EXPECT_EQ(f.answers, (std::vector<std::string>{"2 channel 64 refused: a client advertises at most 64 channels "
                                                 "(kMaxClientChannels in framework/serve/client_protocol.hpp)"}));
}

}  // namespace
}  // namespace rsoi::framework::live
