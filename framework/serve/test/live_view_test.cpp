// The live view's server in-process: its address syntax, the API a page uses, the token, a mode
// command that reaches the deployment, and a port already taken. The WebSocket protocol and the
// page are checked from outside by tests/integration/live_view (Foxglove's client, Chromium).
#include "serve/live_view.hpp"

#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "exec/deployment.hpp"
#include "harness.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/ros2/mapping.hpp"

#include <chrono>
#include <cmath>
#include <thread>

namespace rsoi::framework {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
using nlohmann::json;
using tcp = boost::asio::ip::tcp;

struct Reply {
  unsigned status = 0;
  std::string body;
};

Reply Request(std::uint16_t port, http::verb verb, const std::string& target, const std::string& body = "") {
  boost::asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port));
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, "127.0.0.1");
  if (!body.empty()) {
    req.set(http::field::content_type, "application/json");
    req.body() = body;
  }
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res);
  beast::error_code ec;
  stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  return {res.result_int(), res.body()};
}

TEST(ParseServeAddress, TakesPortAddressAndPortOrNothing) {
  ServeOptions o = ParseServeAddress("");
  EXPECT_EQ(o.address, "127.0.0.1");
  EXPECT_EQ(o.port, 8765);
  o = ParseServeAddress("9000");
  EXPECT_EQ(o.address, "127.0.0.1");
  EXPECT_EQ(o.port, 9000);
  o = ParseServeAddress("0.0.0.0:8080");
  EXPECT_EQ(o.address, "0.0.0.0");
  EXPECT_EQ(o.port, 8080);
  o = ParseServeAddress("[::1]:0");
  EXPECT_EQ(o.address, "::1");
  EXPECT_EQ(o.port, 0);
}

TEST(ParseServeAddress, SaysWhatWasExpected) {
  auto message = [](const char* text) {
    try {
      (void)ParseServeAddress(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("localhost:80"),
            "--serve localhost:80: \"localhost\" is not an IP address (expected [ADDR:]PORT, e.g. 127.0.0.1:8765 or "
            "0.0.0.0:8765)");
  EXPECT_EQ(message("127.0.0.1:99999"),
            "--serve 127.0.0.1:99999: \"99999\" is not a port (expected 0-65535; 0 picks a free one)");
  EXPECT_EQ(message("[::1]8765"), "--serve [::1]8765: expected [ADDR:]PORT, e.g. [::1]:8765");
}

TEST(IsLoopbackAddress, KnowsLoopbackFromTheRest) {
  EXPECT_TRUE(IsLoopbackAddress("127.0.0.1"));
  EXPECT_TRUE(IsLoopbackAddress("127.1.2.3"));
  EXPECT_TRUE(IsLoopbackAddress("::1"));
  EXPECT_FALSE(IsLoopbackAddress("0.0.0.0"));
  EXPECT_FALSE(IsLoopbackAddress("192.168.1.10"));
}

class LiveViewTest : public ::testing::Test {
 protected:
  static json Manifest() {
    json m = testing::DeploymentHarness::Manifest(0.1);
    m["instances"] = {{{"id", "a"}, {"plugin", "test_relay"}}, {{"id", "b"}, {"plugin", "test_relay"}}};
    m["connections"] = {{{"from", "a.out"}, {"to", "b.in"}}};
    m["modes"] = {{"initial", "first"}, {"sets", {{"first", {"a"}}, {"second", {"b"}}}}};
    return m;
  }
  static RunOptions Options(const std::string& token = "") {
    RunOptions ro;
    ro.progress = false;
    ro.serve = ServeOptions{};
    ro.serve->port = 0;
    ro.serve->token = token;
    return ro;
  }
  testing::DeploymentHarness h_{{RSOI_TEST_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(LiveViewTest, ServesThePageTheChannelsAndTheStateBeforeTheRunStarts) {
  Deployment& d = h_.Create(Manifest(), Options());
  ASSERT_NE(d.live_view(), nullptr);
  const std::uint16_t port = d.live_view()->port();
  ASSERT_NE(port, 0);
  EXPECT_EQ(d.live_view()->url(), "http://127.0.0.1:" + std::to_string(port) + "/");

  const Reply page = Request(port, http::verb::get, "/");
  EXPECT_EQ(page.status, 200u);
  EXPECT_NE(page.body.find("<script src=\"app.js\"></script>"), std::string::npos);
  EXPECT_EQ(Request(port, http::verb::get, "/app.js").status, 200u);

  const json info = json::parse(Request(port, http::verb::get, "/api/info").body);
  EXPECT_EQ(info["modes"], json({"first", "second"}));
  std::vector<std::string> topics;
  for (const auto& c : info["channels"]) topics.push_back(c["topic"]);
  // Every output port of the process, connected or not, then the runtime's acknowledgements.
  EXPECT_EQ(topics, (std::vector<std::string>{"/a/out", "/a/wrench", "/b/out", "/b/wrench", "/runtime/mode_ack"}));
  EXPECT_EQ(info["channels"][0]["ros_type"], "geometry_msgs/msg/Vector3Stamped");
  EXPECT_EQ(info["channels"][1]["ros_type"], "geometry_msgs/msg/WrenchStamped");
  EXPECT_EQ(info["channels"][4]["type"], "rsoi.msg.ModeAck/1");
  EXPECT_EQ(info["channels"][4]["ros_type"], "rsoi_msgs/msg/ModeAck");

  const json state = json::parse(Request(port, http::verb::get, "/api/state").body);
  ASSERT_EQ(state["instances"].size(), 2u);
  EXPECT_EQ(state["instances"][0]["id"], "a");
  EXPECT_EQ(state["instances"][0]["state"], "unconfigured");
  EXPECT_EQ(state["connections"][0]["from"], "a.out");

  const Reply missing = Request(port, http::verb::get, "/nothing");
  EXPECT_EQ(missing.status, 404u);
  EXPECT_EQ(json::parse(missing.body)["error"], "no such page: /nothing");
}

TEST_F(LiveViewTest, AModeCommandFromThePageIsAppliedAtTheNextTickAndAcknowledged) {
  Deployment& d = h_.Create(Manifest(), Options());
  const std::uint16_t port = d.live_view()->port();
  const Reply bad = Request(port, http::verb::post, "/api/mode", R"({"to": "second"})");
  EXPECT_EQ(bad.status, 400u);
  EXPECT_EQ(json::parse(bad.body)["error"], "expected {\"mode\": \"<name>\"}");
  const Reply ok = Request(port, http::verb::post, "/api/mode", R"({"mode": "second"})");
  ASSERT_EQ(ok.status, 200u);
  const std::uint64_t id = json::parse(ok.body)["request_id"];
  EXPECT_GT(id, ModeCoordinator::kExternalRequestIds);
  ASSERT_EQ(d.Run(), ExitCode::kOk);
  const json s = d.Summary();
  ASSERT_EQ(s["mode_changes"].size(), 1u);
  EXPECT_EQ(s["mode_changes"][0]["to"], "second");
  EXPECT_EQ(s["mode_changes"][0]["request_id"], id);
  EXPECT_EQ(s["mode_changes"][0]["at_s"], 0.0) << "taken before the first tick";
  EXPECT_EQ(s["mode"], "second");
  EXPECT_EQ(s["serve"]["clients_total"], 0u) << "plain requests are not clients";
}

TEST_F(LiveViewTest, ATokenIsRequiredOnTheApiAndTheWebSocket) {
  Deployment& d = h_.Create(Manifest(), Options("s3cret"));
  const std::uint16_t port = d.live_view()->port();
  EXPECT_EQ(Request(port, http::verb::get, "/").status, 200u) << "the page itself asks for the token";
  const Reply refused = Request(port, http::verb::get, "/api/state");
  EXPECT_EQ(refused.status, 401u);
  EXPECT_EQ(json::parse(refused.body)["error"], "a token is required (?token=...)");
  EXPECT_EQ(Request(port, http::verb::get, "/api/state?token=wrong").status, 401u);
  EXPECT_EQ(Request(port, http::verb::get, "/api/state?token=s3cret").status, 200u);
  EXPECT_EQ(Request(port, http::verb::post, "/api/mode", R"({"mode": "second"})").status, 401u);

  boost::asio::io_context ioc;
  beast::websocket::stream<beast::tcp_stream> ws(ioc);
  beast::get_lowest_layer(ws).connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port));
  ws.set_option(beast::websocket::stream_base::decorator([](beast::websocket::request_type& req) {
    req.set(http::field::sec_websocket_protocol, "foxglove.websocket.v1");
  }));
  beast::websocket::response_type res;
  beast::error_code ec;
  ws.handshake(res, "127.0.0.1", "/", ec);
  EXPECT_EQ(ec, beast::websocket::error::upgrade_declined) << "a WebSocket without the token is refused";
  EXPECT_EQ(d.Summary()["serve"]["refused"], 4u);
}

TEST_F(LiveViewTest, APortAlreadyTakenIsASetupErrorThatSaysSo) {
  Deployment& first = h_.Create(Manifest(), Options());
  RunOptions ro = Options();
  ro.serve->port = first.live_view()->port();
  try {
    (void)h_.Create(Manifest(), ro);
    FAIL() << "two live views on one port";
  } catch (const SetupError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].message, "--serve: cannot listen on 127.0.0.1:" + std::to_string(ro.serve->port) +
                                              ": Address already in use (choose another with --serve PORT)");
  }
}

json RemoteManifest() {
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {{{"id", "robot"}, {"plugin", "test_follower"}, {"inputs", {{"target", {{"remote_input", true}}}}}}};
  return m;
}

TEST_F(LiveViewTest, ARemoteInputTakesWhatAClientPublishesAndNothingNonFinite) {
  Deployment& d = h_.Create(RemoteManifest(), Options());
  const std::uint16_t port = d.live_view()->port();
  const json info = json::parse(Request(port, http::verb::get, "/api/info").body);
  EXPECT_EQ(
      info["remote_inputs"],
      json::parse(
          R"([{"port": "robot.target", "topic": "/robot/target", "ros_type": "geometry_msgs/msg/Vector3Stamped"}])"));

  boost::asio::io_context ioc;
  beast::websocket::stream<beast::tcp_stream> ws(ioc);
  beast::get_lowest_layer(ws).connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port));
  ws.set_option(beast::websocket::stream_base::decorator([](beast::websocket::request_type& req) {
    req.set(http::field::sec_websocket_protocol, "foxglove.websocket.v1");
  }));
  ws.handshake("127.0.0.1", "/");
  beast::flat_buffer in;
  ws.read(in);  // serverInfo
  ws.read(in);  // advertise
  ws.text(true);
  ws.write(boost::asio::buffer(std::string(
      R"({"op": "advertise", "channels": [{"id": 7, "topic": "/robot/target", "encoding": "cdr", "schemaName": "geometry_msgs/msg/Vector3Stamped"}]})")));
  auto publish = [&](const msg::Vector3& v) {
    std::vector<std::uint8_t> cdr;
    ros2::CdrWriter w(cdr);
    ros2::Encode(v, w);
    std::vector<std::uint8_t> frame{0x01, 7, 0, 0, 0};
    frame.insert(frame.end(), cdr.begin(), cdr.end());
    ws.binary(true);
    ws.write(boost::asio::buffer(frame));
  };
  msg::Vector3 bad;
  bad.value = {std::nan(""), 0.0, 0.0};
  publish(bad);
  in.clear();
  ws.read(in);  // the refusal, as a status message
  const json status = json::parse(beast::buffers_to_string(in.data()));
  EXPECT_EQ(status["op"], "status");
  EXPECT_EQ(status["level"], 2);
  EXPECT_EQ(status["message"], "/robot/target: Vector3.value.x is NaN; not delivered");
  msg::Vector3 good;
  good.value = {0.01, 0.02, 0.03};
  publish(good);
  json remote;
  for (int i = 0; i < 200; ++i) {  // the server thread hands it over as it arrives
    remote = d.Summary()["serve"]["remote_inputs"][0];
    if (remote["received"] == 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(remote["received"], 1);
  EXPECT_EQ(remote["rejected"], 1);

  IntraChannel& position = h_.Tap(d, "robot", "position");
  ASSERT_EQ(d.Run(), ExitCode::kOk);
  const auto positions = testing::Drain<msg::Vector3>(position);
  ASSERT_FALSE(positions.empty());
  EXPECT_EQ(positions.back().value, good.value) << "the follower followed the client's target";
}

TEST_F(LiveViewTest, ARemoteInputMustBeAnUnconnectedInputOfAPublishableType) {
  auto message = [&](const json& m) {
    const Diagnostics d = h_.Errors(m);
    return d.empty() ? std::string("valid") : d[0].pointer + ": " + d[0].message;
  };
  json m = RemoteManifest();
  m["instances"][0]["inputs"] = {{"targt", {{"remote_input", true}}}};
  EXPECT_EQ(message(m),
            "/instances/0/inputs/targt/remote_input: \"robot\" (test_follower) has no input \"targt\" (did you mean "
            "\"target\"?); its inputs: \"target\"");
  m["instances"][0]["inputs"] = {{"position", {{"remote_input", true}}}};
  EXPECT_EQ(message(m),
            "/instances/0/inputs/position/remote_input: \"robot.position\" is an output; its inputs: \"target\"");
  m = RemoteManifest();
  m["instances"].push_back({{"id", "cmd"}, {"plugin", "test_relay"}});
  m["connections"] = {{{"from", "cmd.out"}, {"to", "robot.target"}}};
  EXPECT_EQ(message(m),
            "/instances/0/inputs/target/remote_input: \"robot.target\" is fed by a connection (or a ROS 2 "
            "subscription); a remote input takes none: remove \"remote_input\" or the connection");
}

}  // namespace
}  // namespace rsoi::framework
