// `rsoi run --record`: the palpation demo recorded to MCAP, opened by readers we did not write
// (@mcap/core's indexed reader with CRC validation, @foxglove/rosmsg2-serialization decoding
// each channel with the schema stored in the file), value for value what RSOI wrote; a recording
// cut short by SIGKILL still reads up to its last complete chunk; `rsoi bag info`.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rsoi/mcap/mcap.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/ros2/mapping.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
namespace msg = rsoi::msg;

struct Result {
  int code = -1;
  std::string out;
};

Result Shell(const std::string& cmd) {
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 65536> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Result Rsoi(const std::string& args) { return Shell(std::string(RSOI_BINARY) + " " + args + " 2>/dev/null"); }

/// The npm readers, run by Node with the packages scripts/setup installed into the build tree.
Result Node(const std::string& script, const std::string& args) {
  return Shell("RSOI_NODE_MODULES=" + std::string(RSOI_NODE_MODULES) + " " + RSOI_NODE + " " + RSOI_SOURCE_DIR +
               "/tests/interop/node/" + script + " " + args);
}

fs::path Temp(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("rsoi_record_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// ---- what a ROS 2 reader should see for each RSOI value (the mapping, restated field by field) --

json Stamp(const msg::Header& h) {
  const auto t = rsoi::ros2::ToRosTime(h.stamp_ns);
  return {{"stamp", {{"sec", t.sec}, {"nanosec", t.nanosec}}}, {"frame_id", h.frame_id}};
}
json Xyz(const Eigen::Vector3d& v) { return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }
json Quat(const Eigen::Quaterniond& q) { return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}; }

/// The value a ROS 2 reader should decode from part `part` of the RSOI value in `bytes`.
json Expected(const std::string& ros_type, const std::vector<std::uint8_t>& bytes) {
  using rsoi::ros2::Decode;
  if (ros_type == "geometry_msgs/msg/PoseStamped") {
    msg::Pose v;
    Decode(bytes, v);
    return {{"header", Stamp(v.header)},
            {"pose", {{"position", Xyz(v.position)}, {"orientation", Quat(v.orientation)}}}};
  }
  if (ros_type == "geometry_msgs/msg/TwistStamped") {
    msg::Twist v;
    Decode(bytes, v);
    return {{"header", Stamp(v.header)}, {"twist", {{"linear", Xyz(v.linear)}, {"angular", Xyz(v.angular)}}}};
  }
  if (ros_type == "geometry_msgs/msg/WrenchStamped") {
    msg::Wrench v;
    Decode(bytes, v);
    return {{"header", Stamp(v.header)}, {"wrench", {{"force", Xyz(v.force)}, {"torque", Xyz(v.torque)}}}};
  }
  if (ros_type == "geometry_msgs/msg/TransformStamped") {
    msg::Transform v;
    Decode(bytes, v);
    return {{"header", Stamp(v.header)},
            {"child_frame_id", v.child_frame_id},
            {"transform", {{"translation", Xyz(v.translation)}, {"rotation", Quat(v.rotation)}}}};
  }
  if (ros_type == "rsoi_msgs/msg/ContactEvent") {
    msg::ContactEvent v;
    Decode(bytes, v);
    return {{"header", Stamp(v.header)},
            {"in_contact", v.in_contact},
            {"location", Xyz(v.location)},
            {"normal_force", v.normal_force}};
  }
  if (ros_type == "rsoi_msgs/msg/TissueEstimate") {
    msg::TissueEstimate v;
    Decode(bytes, v);
    return {{"header", Stamp(v.header)},
            {"model", v.model},
            {"parameter_names", v.parameter_names},
            {"parameters", v.parameters},
            {"stiffness", v.stiffness},
            {"stiffness_index", v.stiffness_index},
            {"converged", v.converged},
            {"residual", v.residual},
            {"in_contact", v.in_contact},
            {"contact_location", Xyz(v.contact_location)}};
  }
  if (ros_type == "sensor_msgs/msg/CameraInfo") {
    msg::CameraInfo v;
    Decode(bytes, v);
    return {{"header", Stamp(v.header)},
            {"height", v.height},
            {"width", v.width},
            {"distortion_model", v.distortion_model},
            {"d", v.d},
            {"k", v.k},
            {"r", v.r},
            {"p", v.p}};
  }
  if (ros_type == "sensor_msgs/msg/Image") {
    msg::Image v;
    Decode(bytes, v);
    std::vector<int> head;
    for (std::size_t i = 0; i < std::min<std::size_t>(8, v.data->size()); ++i) head.push_back((*v.data)[i]);
    return {{"header", Stamp(v.header)},     {"height", v.height}, {"width", v.width},
            {"encoding", v.encoding},        {"is_bigendian", 0},  {"step", v.stride},
            {"data_length", v.data->size()}, {"data_head", head}};
  }
  return nullptr;
}

/// A decoded array as the dump prints it: a plain array, or {"length", "head"} when cut.
std::pair<std::size_t, json> LengthAndHead(const json& a, std::size_t n) {
  if (a.is_object())
    return {a.at("length").get<std::size_t>(),
            json(a.at("head").begin(), a.at("head").begin() + std::min(n, a.at("head").size()))};
  return {a.size(), json(a.begin(), a.begin() + std::min(n, a.size()))};
}

/// Compares what Node decoded with what RSOI meant, field by field (numbers exactly: doubles
/// survive JSON both ways).
void ExpectSame(const json& expected, const json& got, const std::string& where) {
  for (auto it = expected.begin(); it != expected.end(); ++it) {
    const std::string path = where + "." + it.key();
    if (it.key() == "data_length" || it.key() == "data_head") continue;
    ASSERT_TRUE(got.contains(it.key())) << path << " missing in " << got.dump().substr(0, 300);
    if (it->is_object()) {
      ExpectSame(*it, got[it.key()], path);
    } else if (it->is_array()) {
      const auto [length, head] = LengthAndHead(got[it.key()], it->size());
      EXPECT_EQ(length, it->size()) << path;
      EXPECT_EQ(head, json(it->begin(), it->begin() + head.size())) << path;
    } else if (it->is_number()) {
      EXPECT_EQ(got[it.key()].get<double>(), it->get<double>()) << path;
    } else {
      EXPECT_EQ(got[it.key()], *it) << path;
    }
  }
  if (expected.contains("data_length")) {
    const auto [length, head] = LengthAndHead(got.at("data"), 8);
    EXPECT_EQ(length, expected["data_length"].get<std::size_t>()) << where << ".data";
    EXPECT_EQ(head, expected["data_head"]) << where << ".data";
  }
}

/// Every message of a recording, read by RSOI's own reader, per topic in log-time order.
std::map<std::string, std::vector<std::pair<std::string, std::vector<std::uint8_t>>>> ReadOwn(const fs::path& file) {
  rsoi::mcap::MessageReader reader(file.string());
  std::map<std::uint16_t, const rsoi::mcap::ChannelInfo*> channels;
  for (const auto& c : reader.info().channels) channels[c.id] = &c;
  std::map<std::string, std::vector<std::pair<std::string, std::vector<std::uint8_t>>>> out;
  rsoi::mcap::Message m;
  while (reader.Next(m)) {
    const auto* c = channels.at(m.channel_id);
    out[c->topic].emplace_back(c->schema_name, m.data);
  }
  return out;
}

class RecordTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RecordTest, ThePalpationDemoRecordedOpensInTheNpmReadersValueForValue) {
  const fs::path dir = Temp("demo_" + GetParam());
  const fs::path file = dir / "palpation.mcap";
  ASSERT_EQ(Rsoi("run manifests/palpation.json -q --duration 0.3 --record-chunk-kib 256 --out " +
                 (dir / "out").string() + " --record " + file.string() + " --record-compression " + GetParam())
                .code,
            0);
  std::ifstream summary_file(dir / "out/summary.json");
  const json summary = json::parse(summary_file);
  const json& rec = summary.at("recording");
  EXPECT_EQ(rec["dropped"], 0) << "the sim clock waits for the recorder";
  EXPECT_FALSE(rec.contains("error"));
  EXPECT_EQ(rec["compression"], GetParam());

  // rsoi bag info: every stream, with the summary's counts.
  const Result info = Rsoi("bag info --json " + file.string());
  ASSERT_EQ(info.code, 0) << info.out;
  const json bag = json::parse(info.out);
  EXPECT_FALSE(bag["truncated"].get<bool>());
  EXPECT_TRUE(bag["indexed"].get<bool>());
  EXPECT_EQ(bag["compression"], GetParam());
  EXPECT_GT(bag["chunks"].get<int>(), 3);
  std::map<std::string, std::uint64_t> counts;
  for (const auto& t : bag["topics"]) counts[t["topic"]] = t["count"];
  std::uint64_t recorded = 0, messages = 0;
  for (const auto& s : rec["streams"]) {
    const std::string topic = s["topic"];
    recorded += s["recorded"].get<std::uint64_t>();
    // A StereoImage is two messages (/left, /right), a CameraInfo two (the topic, /right).
    const std::string type = s["type"];  // "rsoi.msg.Pose/1"
    const auto slash = type.rfind('/');
    const rsoi::ros2::Mapping* m = rsoi::ros2::FindMapping(type.substr(0, slash), std::stoi(type.substr(slash + 1)));
    ASSERT_NE(m, nullptr) << s["type"];
    for (const auto& part : m->parts) {
      EXPECT_EQ(counts[topic + std::string(part.suffix)], s["recorded"]) << topic << part.suffix;
      messages += s["recorded"].get<std::uint64_t>();
    }
  }
  EXPECT_EQ(counts["/slave/measured_cp"], 300u);
  EXPECT_GT(counts["/camera/stereo/left"], 5u);
  EXPECT_GT(recorded, 3000u);

  // @mcap/core + @foxglove/rosmsg2-serialization: the file validates (CRCs included) and every
  // message decodes with the schema stored in the file, to the values RSOI wrote.
  const Result dump = Node("mcap_dump.mjs", "--max-array 8 " + file.string());
  ASSERT_EQ(dump.code, 0) << dump.out.substr(0, 2000);
  const json d = json::parse(dump.out);
  EXPECT_TRUE(d["indexed"].get<bool>());
  EXPECT_EQ(d["profile"], "ros2");
  for (const auto& c : d["channels"]) {
    EXPECT_EQ(c["message_encoding"], "cdr") << c["topic"];
    EXPECT_EQ(c["schema_encoding"], "ros2msg") << c["topic"];
    EXPECT_TRUE(c["metadata"].contains("offered_qos_profiles")) << c["topic"];
  }
  std::map<std::string, std::size_t> next;
  const auto own = ReadOwn(file);
  std::size_t compared = 0;
  for (const auto& m : d["messages"]) {
    const std::string topic = m["topic"];
    const auto& list = own.at(topic);
    const std::size_t i = next[topic]++;
    ASSERT_LT(i, list.size()) << topic;
    const json expected = Expected(list[i].first, list[i].second);
    ASSERT_FALSE(expected.is_null()) << "no expectation for " << list[i].first;
    ExpectSame(expected, m["value"], topic + "[" + std::to_string(i) + "]");
    if (::testing::Test::HasFailure()) return;
    ++compared;
  }
  EXPECT_EQ(compared, messages);
}

INSTANTIATE_TEST_SUITE_P(Compression, RecordTest, ::testing::Values("none", "lz4", "zstd"));

TEST(Record, ARecordingCutShortBySigkillReadsUpToItsLastCompleteChunk) {
  const fs::path dir = Temp("killed");
  const fs::path file = dir / "killed.mcap";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    freopen("/dev/null", "w", stderr);
    freopen("/dev/null", "w", stdout);
    execl(RSOI_BINARY, RSOI_BINARY, "run", "manifests/palpation.json", "-q", "--duration", "600", "--record-chunk-kib",
          "128", "--out", (dir / "out").c_str(), "--record", file.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Killed once a few chunks are on disk.
  for (int i = 0; i < 600 && (!fs::exists(file) || fs::file_size(file) < (4u << 20)); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  const Result info = Rsoi("bag info --json " + file.string());
  ASSERT_EQ(info.code, 0) << info.out;
  const json bag = json::parse(info.out);
  EXPECT_TRUE(bag["truncated"].get<bool>());
  EXPECT_FALSE(bag["indexed"].get<bool>());
  EXPECT_GT(bag["messages"].get<std::uint64_t>(), 0u);  // how many depends on how far the images had got
  const Result text = Rsoi("bag info " + file.string());
  EXPECT_NE(text.out.find("Truncated:         yes"), std::string::npos) << text.out;

  // The stream reader of @mcap/core reads the same messages.
  const Result dump = Node("mcap_dump.mjs", "--no-messages " + file.string());
  ASSERT_EQ(dump.code, 0) << dump.out.substr(0, 2000);
  const json d = json::parse(dump.out);
  EXPECT_FALSE(d["indexed"].get<bool>());
  std::uint64_t node_count = 0;
  for (const auto& c : d["channels"]) node_count += c["count"].get<std::uint64_t>();
  EXPECT_EQ(node_count, bag["messages"].get<std::uint64_t>());
}

TEST(Record, AnUnwritablePathIsASetupErrorAndADiskThatFillsKeepsTheRunGoingUnlessCritical) {
  const fs::path dir = Temp("unwritable");
  Result r = Shell(std::string(RSOI_BINARY) + " run manifests/hello.json -q --out " + (dir / "out").string() +
                   " --record /nonexistent/dir/x.mcap 2>&1");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("--record: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("/nonexistent/dir/x.mcap"), std::string::npos) << r.out;

  // /dev/full refuses the file's first bytes: a setup error too, before anything runs.
  r = Shell(std::string(RSOI_BINARY) + " run manifests/hello.json -q --out " + (dir / "devfull").string() +
            " --record /dev/full 2>&1");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("manifests/hello.json: --record: /dev/full: write failed at byte 0: No space left on device"),
            std::string::npos)
      << r.out;

  // A disk that fills mid-run (a 64 KiB file-size limit, SIGXFSZ ignored so a write past it
  // fails with EFBIG): the run completes, its outcome unchanged; the summary says why the
  // recording stopped, and the file reads up to its last complete chunk.
  const std::string limited =
      "bash -c 'trap \"\" XFSZ; ulimit -f 64; exec " + std::string(RSOI_BINARY) + " \"$@\"' rsoi ";
  const fs::path full = dir / "full.mcap";
  r = Shell(limited + "run manifests/hello.json -q --record-chunk-kib 8 --out " + (dir / "full").string() +
            " --record " + full.string() + " 2>/dev/null");
  EXPECT_EQ(r.code, 0);
  std::ifstream summary_file(dir / "full/summary.json");
  const json s = json::parse(summary_file);
  EXPECT_EQ(s["stop_reason"], "completed");
  ASSERT_TRUE(s["recording"].contains("error")) << s["recording"].dump();
  EXPECT_NE(s["recording"]["error"].get<std::string>().find("File too large"), std::string::npos)
      << s["recording"].dump();
  EXPECT_GT(s["recording"]["recorded"].get<std::uint64_t>(), 0u);
  const Result info = Rsoi("bag info --json " + full.string());
  ASSERT_EQ(info.code, 0) << info.out;
  const json bag = json::parse(info.out);
  EXPECT_TRUE(bag["truncated"].get<bool>());
  EXPECT_GT(bag["messages"].get<std::uint64_t>(), 0u);

  // ... unless the recording is critical: then it stops the deployment as a critical fault.
  r = Shell(limited + "run manifests/hello.json -q --record-chunk-kib 8 --record-critical --out " +
            (dir / "critical").string() + " --record " + (dir / "critical.mcap").string() + " 2>/dev/null");
  EXPECT_EQ(r.code, 3);
  std::ifstream critical_file(dir / "critical/summary.json");
  const json c = json::parse(critical_file);
  EXPECT_NE(c["stop_reason"].get<std::string>().find("the recording " + (dir / "critical.mcap").string() + " failed"),
            std::string::npos)
      << c["stop_reason"];
}

TEST(Record, AManifestsRecordSectionChoosesPortsAndCompressionAndABadPortIsNamed) {
  const fs::path dir = Temp("section");
  std::ifstream hello_file(std::string(RSOI_SOURCE_DIR) + "/manifests/hello.json");
  json m = json::parse(hello_file);
  m["record"] = {{"file", "run.mcap"}, {"ports", {"source.vector3"}}, {"compression", "lz4"}, {"chunk_kib", 16}};
  const fs::path manifest = dir / "hello_recorded.json";
  std::ofstream(manifest) << m.dump(2);
  ASSERT_EQ(Rsoi("run " + manifest.string() + " -q --out " + (dir / "out").string()).code, 0);
  const Result info = Rsoi("bag info --json " + (dir / "out/run.mcap").string());
  ASSERT_EQ(info.code, 0) << info.out;
  const json bag = json::parse(info.out);
  ASSERT_EQ(bag["topics"].size(), 1u);
  EXPECT_EQ(bag["topics"][0]["topic"], "/source/vector3");
  EXPECT_EQ(bag["topics"][0]["type"], "geometry_msgs/msg/Vector3Stamped");
  EXPECT_EQ(bag["topics"][0]["count"], 2000);
  EXPECT_EQ(bag["compression"], "lz4");
  EXPECT_GT(bag["chunks"].get<int>(), 4);

  // rsoi bag echo: the topic's messages as JSON lines, from the RSOI type's field list.
  const Result echo = Rsoi("bag echo " + (dir / "out/run.mcap").string() + " /source/vector3 -n 3");
  ASSERT_EQ(echo.code, 0);
  std::istringstream lines(echo.out);
  std::string line;
  std::vector<json> echoed;
  while (std::getline(lines, line)) echoed.push_back(json::parse(line));
  ASSERT_EQ(echoed.size(), 3u);
  EXPECT_EQ(echoed[2]["log_time_ns"], 2'000'000);
  EXPECT_EQ(echoed[2]["value"]["header"]["seq"], 3);
  EXPECT_EQ(echoed[2]["value"]["header"]["frame_id"], "world");
  EXPECT_TRUE(echoed[2]["value"]["value"]["x"].is_number());
  const Result typo =
      Shell(std::string(RSOI_BINARY) + " bag echo " + (dir / "out/run.mcap").string() + " /source/vectr3 2>&1");
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.out.find(
                "has no topic \"/source/vectr3\" (did you mean \"/source/vector3\"?); its topics: \"/source/vector3\""),
            std::string::npos)
      << typo.out;

  // The command line overrides the file and the compression.
  ASSERT_EQ(Rsoi("run " + manifest.string() + " -q --out " + (dir / "out2").string() + " --record " +
                 (dir / "cli.mcap").string() + " --record-compression zstd")
                .code,
            0);
  EXPECT_EQ(json::parse(Rsoi("bag info --json " + (dir / "cli.mcap").string()).out)["compression"], "zstd");

  m["record"]["ports"] = {"source.vectr3", "recorder.in"};
  std::ofstream(manifest) << m.dump(2);
  const Result bad = Shell(std::string(RSOI_BINARY) + " validate " + manifest.string() + " 2>&1");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("/record/ports/0: \"source\" (signal_source) has no output \"vectr3\" (did you mean "
                         "\"vector3\"?) to record; its outputs: \"vector3\", \"wrench\""),
            std::string::npos)
      << bad.out;
  EXPECT_NE(bad.out.find("/record/ports/1: \"recorder\" (csv_sink) has no output \"in\" to record; its outputs: none"),
            std::string::npos)
      << bad.out;
}

}  // namespace
