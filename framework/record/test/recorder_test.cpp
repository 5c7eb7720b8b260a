// The recorder on its own: a producer thread pushing while the writer drains; lossless taps wait,
// others drop and count; a type with a field list but no ROS 2 mapping goes as JSON; metadata
// and the summary land in the file.
#include "record/recorder.hpp"

#include <filesystem>
#include <thread>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"

namespace rsoi::framework {
namespace {

namespace fs = std::filesystem;

/// A lab's own message type: described, but without a ROS 2 mapping.
struct LabReading {
  RSOI_MESSAGE_TYPE("lab.Reading", 1);
  msg::Header header;
  double value = 0;
  std::string note;
  RSOI_FIELDS(LabReading, header, value, note);
};

/// ... and one with neither.
struct Opaque {
  RSOI_MESSAGE_TYPE("lab.Opaque", 1);
  msg::Header header;
};

std::string Temp(const std::string& name) {
  return (fs::path(::testing::TempDir()) / ("rsoi_recorder_" + std::to_string(getpid()) + "_" + name + ".mcap"))
      .string();
}

TEST(Recorder, LosslessTapsWaitForTheWriterAndEveryMessageIsInTheFile) {
  RecordOptions o;
  o.path = Temp("lossless");
  o.queue_depth = 4;  // far smaller than the burst: the producer must wait
  o.lossless = true;
  o.chunk_size = 4096;
  Recorder r(o, nullptr);
  auto* wrench = r.AddStream("/arm/wrench", TypeOpsOf<msg::Wrench>());
  auto* lab = r.AddStream("/lab/reading", TypeOpsOf<LabReading>());
  r.Start({{"version", "test"}, {"manifest", "{}"}});
  std::thread producer([&] {
    for (std::int64_t k = 0; k < 5000; ++k) {
      msg::Wrench w;
      w.header = {k * 1'000'000, "arm", static_cast<std::uint64_t>(k + 1)};
      w.force = {0.001 * static_cast<double>(k), 0, -1};
      wrench->Push(&w, k * 1'000'000);
      if (k % 10 == 0) {
        LabReading l;
        l.header.stamp_ns = k * 1'000'000;
        l.value = static_cast<double>(k);
        l.note = "k=" + std::to_string(k);
        lab->Push(&l, k * 1'000'000);
      }
    }
  });
  producer.join();
  r.Finish({{"stop_reason", "completed"}});
  const auto streams = r.Streams();
  ASSERT_EQ(streams.size(), 2u);
  EXPECT_EQ(streams[0].recorded, 5000u);
  EXPECT_EQ(streams[0].dropped, 0u);
  EXPECT_EQ(streams[0].ros_type, "geometry_msgs/msg/WrenchStamped");
  EXPECT_EQ(streams[1].recorded, 500u);
  EXPECT_EQ(streams[1].ros_type, "json");

  mcap::MessageReader reader(o.path);
  const auto& info = reader.info();
  EXPECT_TRUE(info.summary);
  EXPECT_EQ(info.message_count, 5500u);
  ASSERT_EQ(info.channels.size(), 2u);
  EXPECT_EQ(info.channels[1].message_encoding, "json");
  EXPECT_EQ(info.channels[1].metadata.at("rsoi_type"), "lab.Reading/1");
  ASSERT_EQ(info.metadata.size(), 2u);
  EXPECT_EQ(info.metadata[0].first, "rsoi");
  EXPECT_EQ(info.metadata[1].first, "rsoi_summary");
  EXPECT_EQ(nlohmann::json::parse(info.metadata[1].second.at("summary"))["stop_reason"], "completed");
  mcap::Message m;
  std::uint64_t wrenches = 0;
  while (reader.Next(m)) {
    if (m.channel_id == info.channels[1].id) {
      const auto j = nlohmann::json::parse(std::string(m.data.begin(), m.data.end()));
      EXPECT_EQ(j["note"], "k=" + std::to_string(j["value"].get<int>()));
      continue;
    }
    msg::Wrench w;
    ros2::Decode(m.data, w);
    EXPECT_EQ(m.sequence, wrenches + 1);
    EXPECT_EQ(m.log_time, wrenches * 1'000'000);
    EXPECT_EQ(w.force.x(), 0.001 * static_cast<double>(wrenches));
    ++wrenches;
  }
  EXPECT_EQ(wrenches, 5000u);
  fs::remove(o.path);
}

TEST(Recorder, AFullTapUnderTheRealClockDropsAndCountsWithoutWaiting) {
  RecordOptions o;
  o.path = Temp("drops");
  o.queue_depth = 8;
  Recorder r(o, nullptr);
  auto* tap = r.AddStream("/arm/pose", TypeOpsOf<msg::Pose>());
  // Not started: nothing drains, so the ninth push onwards drop.
  msg::Pose p;
  for (int k = 0; k < 20; ++k) tap->Push(&p, k);
  EXPECT_EQ(r.Streams()[0].dropped, 12u);
  r.Start({});
  r.Finish({});
  EXPECT_EQ(r.Streams()[0].recorded, 8u);
  EXPECT_EQ(r.Summary()["dropped"], 12u);
  fs::remove(o.path);
}

TEST(Recorder, ATypeWithNeitherMappingNorFieldListIsRefused) {
  Recorder r(RecordOptions{.path = Temp("opaque")}, nullptr);
  EXPECT_FALSE(Recorder::Recordable(TypeOpsOf<Opaque>()));
  try {
    r.AddStream("/x", TypeOpsOf<Opaque>());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "lab.Opaque/1 has neither a ROS 2 mapping nor a field list");
  }
}

TEST(Recorder, TopicNamesAreValidRosNames) {
  EXPECT_EQ(RosTopicName("slave", "measured_cp"), "/slave/measured_cp");
  EXPECT_EQ(RosTopicName("left-camera", "2d.points"), "/left_camera/_d_points");
}

}  // namespace
}  // namespace rsoi::framework
