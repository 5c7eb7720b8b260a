// mcap_player plays a recording onto its ports: each tick everything logged before the next one,
// headers as recorded, multi-part values (a stereo pair) whole; unknown or mistyped channels are
// refused naming the channels that would do.
#include <filesystem>

#include <gtest/gtest.h>
#include <unistd.h>

#include "harness.hpp"
#include "rsoi/mcap/mcap.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/ros2/mapping.hpp"

namespace rsoi {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class McapPlayerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = (fs::path(::testing::TempDir()) /
             ("rsoi_mcap_player_" + std::to_string(getpid()) + "_" + testing::CurrentTestName() + ".mcap"))
                .string();
    // A recording: a Pose every 2.5 ms (not on the player's 1 ms grid) and a stereo pair at
    // 5 ms and 7 ms.
    mcap::Writer w;
    w.Open(file_, {.compression = mcap::Compression::kLz4, .chunk_size = 512});
    auto schema = [&](std::string_view type) { return w.AddSchema(type, "ros2msg", ros2::MsgSchema(type)); };
    const auto pose_schema = schema("geometry_msgs/msg/PoseStamped");
    const auto image_schema = schema("sensor_msgs/msg/Image");
    const auto pose_channel = w.AddChannel(pose_schema, "/slave/measured_cp", "cdr");
    const auto left = w.AddChannel(image_schema, "/camera/stereo/left", "cdr");
    const auto right = w.AddChannel(image_schema, "/camera/stereo/right", "cdr");
    std::vector<std::uint8_t> bytes;
    ros2::CdrWriter cdr(bytes);
    for (int k = 0; k < 8; ++k) {
      msg::Pose p;
      p.header = {2'500'000 * k + 17, "slave", static_cast<std::uint64_t>(100 + k)};
      p.position = {0.001 * k, -0.5, 1.0 / 3.0};
      ros2::Encode(p, cdr);
      w.Write(pose_channel, static_cast<std::uint32_t>(p.header.seq), static_cast<std::uint64_t>(2'500'000 * k), 0,
              bytes.data(), bytes.size());
      poses_.push_back(p);
    }
    for (int k = 0; k < 2; ++k) {
      msg::StereoImage s;
      s.header = {5'000'000 + 2'000'000 * k, "camera", static_cast<std::uint64_t>(k + 1)};
      for (msg::Image* i : {&s.left, &s.right}) {
        i->header = s.header;
        i->width = 3, i->height = 1, i->stride = 3, i->encoding = "mono8";
        i->data = std::make_shared<const std::vector<std::uint8_t>>(std::vector<std::uint8_t>{
            1, static_cast<std::uint8_t>(k), static_cast<std::uint8_t>(i == &s.left ? 7 : 9)});
      }
      for (std::size_t part = 0; part < 2; ++part) {
        ros2::FindMapping("rsoi.msg.StereoImage", 1)->encode(&s, part, 0, cdr);
        w.Write(part == 0 ? left : right, static_cast<std::uint32_t>(k + 1),
                static_cast<std::uint64_t>(s.header.stamp_ns), 0, bytes.data(), bytes.size());
      }
      pairs_.push_back(s);
    }
    w.Close();
  }
  void TearDown() override { fs::remove(file_); }

  json Manifest(const json& topics) {
    json m = testing::DeploymentHarness::Manifest(0.02);
    m["instances"] = {{{"id", "player"}, {"plugin", "mcap_player"}, {"config", {{"file", file_}, {"topics", topics}}}}};
    return m;
  }

  std::string file_;
  std::vector<msg::Pose> poses_;
  std::vector<msg::StereoImage> pairs_;
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(McapPlayerTest, PlaysEveryMessageLoggedBeforeTheNextTickWithItsRecordedHeader) {
  auto& d = h_.Create(Manifest({{"pose", "/slave/measured_cp"}, {"stereo", "/camera/stereo"}}));
  auto& pose = h_.Tap(d, "player", "pose");
  auto& stereo = h_.Tap(d, "player", "stereo");
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  std::vector<msg::Pose> got;
  std::vector<TimeNs> at;
  msg::Pose p;
  rsoi::detail::SampleInfo info;
  while (pose.Pop(&p, &info)) {
    got.push_back(p);
    at.push_back(info.write_time);
  }
  ASSERT_EQ(got.size(), poses_.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_TRUE(msg::Equal(got[k], poses_[k])) << k;
    // Logged at 2.5 k ms: played by the tick before, at floor(2.5 k) ms.
    EXPECT_EQ(at[k], static_cast<TimeNs>(k * 5 / 2) * 1'000'000) << k;
  }
  const auto pairs = testing::Drain<msg::StereoImage>(stereo);
  ASSERT_EQ(pairs.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(pairs[k].header.seq, k + 1);
    EXPECT_EQ(*pairs[k].left.data, *pairs_[k].left.data);
    EXPECT_EQ(*pairs[k].right.data, *pairs_[k].right.data);
  }
}

TEST_F(McapPlayerTest, AnUnknownOrMistypedTopicIsRefusedNamingTheChannelsThatWouldDo) {
  auto& d = h_.Create(Manifest({{"pose", "/slave/measured_cv"}}));
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  std::string err = d.FindInstance("player")->stats().last_error;
  EXPECT_NE(err.find("/instances/0/config/topics/pose: no channel /slave/measured_cv in " + file_ +
                     " (its geometry_msgs/msg/PoseStamped channels: /slave/measured_cp)"),
            std::string::npos)
      << err;

  auto& e = h_.Create(Manifest({{"image", "/slave/measured_cp"}}));
  EXPECT_EQ(e.Run(), framework::ExitCode::kSetup);
  err = e.FindInstance("player")->stats().last_error;
  EXPECT_NE(err.find("channel /slave/measured_cp holds geometry_msgs/msg/PoseStamped (cdr), but port image plays "
                     "sensor_msgs/msg/Image (cdr) (its sensor_msgs/msg/Image channels: /camera/stereo/left, "
                     "/camera/stereo/right)"),
            std::string::npos)
      << err;
}

}  // namespace
}  // namespace rsoi
