// Record and replay: the palpation demo (a small camera, the first 25 s) recorded to MCAP, then
// its estimator, overlay and evaluation re-run on the recording by mcap_player: the same
// estimates message for message, the same metrics.json and the same overlay PNGs, byte for byte.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rsoi/mcap/mcap.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int Rsoi(const std::string& args) {
  const int status = std::system((std::string(RSOI_BINARY) + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

json Load(const fs::path& p) { return json::parse(Slurp(p)); }

fs::path Write(const fs::path& p, const json& j) {
  std::ofstream(p) << j.dump(2);
  return p;
}

/// The messages of one topic, in log-time order: (log time, sequence, bytes).
std::vector<std::tuple<std::uint64_t, std::uint32_t, std::vector<std::uint8_t>>> Topic(const fs::path& file,
                                                                                       const std::string& topic) {
  rsoi::mcap::MessageReader reader(file.string());
  std::uint16_t id = 0;
  for (const auto& c : reader.info().channels) {
    if (c.topic == topic) id = c.id;
  }
  std::vector<std::tuple<std::uint64_t, std::uint32_t, std::vector<std::uint8_t>>> out;
  rsoi::mcap::Message m;
  while (reader.Next(m)) {
    if (m.channel_id == id) out.emplace_back(m.log_time, m.sequence, m.data);
  }
  return out;
}

TEST(Replay, APalpationRecordingReRunsItsEstimatorOverlayAndEvaluationIdentically) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("rsoi_replay_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const json demo = Load(fs::path(RSOI_SOURCE_DIR) / "manifests/palpation.json");

  // A: the demo with a 160 x 96 camera (the same view: the focal length scaled with it), 25 s.
  json a = demo;
  a["duration"] = 25.0;
  for (auto& i : a["instances"]) {
    if (i["id"] == "camera") i["config"].update({{"width", 160}, {"height", 96}, {"focal_px", 350}});
  }
  const fs::path recording = dir / "a.mcap";
  ASSERT_EQ(Rsoi("run " + Write(dir / "a.json", a).string() + " -q --out " + (dir / "a").string() + " --record " +
                 recording.string() + " --record-compression lz4"),
            0);

  // B: the player in place of the testbed, feeding A's estimator, overlay and evaluation as they were.
  json b = a;
  b["name"] = "palpation_replay";
  json instances = json::array();
  instances.push_back({{"id", "player"},
                       {"plugin", "mcap_player"},
                       {"config",
                        {{"file", "set by rsoi replay.mcap"},
                         {"topics",
                          {{"pose", "/slave/measured_cp"},
                           {"twist", "/slave/measured_cv"},
                           {"wrench", "/force_sensor/wrench"},
                           {"contact", "/force_sensor/contact"},
                           {"stereo", "/camera/stereo"},
                           {"camera_info", "/camera/camera_info"},
                           {"transform", "/registration/camera_to_robot"},
                           {"transform_2", "/registration/local_to_robot"}}}}}});
  const std::map<std::string, std::string> replaced{{"slave.measured_cp", "player.pose"},
                                                    {"slave.measured_cv", "player.twist"},
                                                    {"force_sensor.wrench", "player.wrench"},
                                                    {"force_sensor.contact", "player.contact"},
                                                    {"camera.stereo", "player.stereo"},
                                                    {"camera.camera_info", "player.camera_info"},
                                                    {"registration.camera_to_robot", "player.transform"},
                                                    {"registration.local_to_robot", "player.transform_2"}};
  const std::vector<std::string> kept{"estimator", "overlay", "write_left", "write_right", "write_map", "evaluation"};
  for (const auto& i : a["instances"]) {
    if (std::find(kept.begin(), kept.end(), i["id"].get<std::string>()) != kept.end()) instances.push_back(i);
  }
  json connections = json::array();
  for (json c : a["connections"]) {
    const std::string to = c["to"].get<std::string>();
    if (std::find(kept.begin(), kept.end(), to.substr(0, to.find('.'))) == kept.end()) continue;
    if (const auto it = replaced.find(c["from"].get<std::string>()); it != replaced.end()) c["from"] = it->second;
    connections.push_back(c);
  }
  b["instances"] = instances;
  b["connections"] = connections;
  // rsoi replay FILE M: every mcap_player of M plays FILE.
  ASSERT_EQ(Rsoi("replay " + recording.string() + " " + Write(dir / "b.json", b).string() + " -q --out " +
                 (dir / "b").string() + " --record " + (dir / "b.mcap").string()),
            0);

  // The same estimates, message for message (bytes, log times and sequence numbers).
  const auto estimates_a = Topic(recording, "/estimator/estimate");
  const auto estimates_b = Topic(dir / "b.mcap", "/estimator/estimate");
  ASSERT_GT(estimates_a.size(), 20000u);
  ASSERT_EQ(estimates_a.size(), estimates_b.size());
  for (std::size_t i = 0; i < estimates_a.size(); ++i) {
    ASSERT_EQ(estimates_a[i], estimates_b[i]) << "estimate " << i << " differs";
  }
  // The same metrics and pictures.
  const json metrics = Load(dir / "a/metrics.json");
  EXPECT_GT(metrics["palpations"].get<int>(), 10) << "a recording with palpations in it";
  EXPECT_EQ(metrics, Load(dir / "b/metrics.json"));
  for (const char* png : {"overlay_left.png", "overlay_right.png", "stiffness_map.png"}) {
    const std::string first = Slurp(dir / "a" / png);
    EXPECT_FALSE(first.empty()) << png;
    EXPECT_TRUE(first == Slurp(dir / "b" / png)) << png << " differs";
  }
  fs::remove_all(dir);
}

TEST(Replay, AManifestWithoutAPlayerIsRefused) {
  const std::string cmd = std::string(RSOI_BINARY) + " replay " + RSOI_SOURCE_DIR +
                          "/plugins/source/mcap_player/data/example.mcap manifests/hello.json 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  std::string out;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(out.find("manifests/hello.json: no mcap_player instance to play "), std::string::npos) << out;
}

}  // namespace
