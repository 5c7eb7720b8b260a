// Deployments split over several rsoi processes on loopback, talking Cyclone DDS. Each test uses
// its own DDS domain and partition so parallel ctest runs never see each other. Behaviour is
// checked from each process's summary.json and CSV files; the sleeps only order the events
// (start, kill, restart) and every window is many deadlines long.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "csv_table.hpp"
#include "rsoi_process.hpp"
#include "samples.hpp"
#include "transport/dds/dds_transport.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using rsoi::testing::CsvTable;

const std::string kDir = "tests/integration/multiprocess/";

using rsoi::testing::Connection;
using rsoi::testing::Partition;
using rsoi::testing::RsoiProcess;
using rsoi::testing::Sleep;
using rsoi::testing::Slurp;
using rsoi::testing::Summary;
using rsoi::testing::Temp;

std::vector<std::string> Args(const std::string& manifest, const std::string& process, const fs::path& out, int domain,
                              const std::string& partition, double duration) {
  return {kDir + manifest,
          "--process",
          process,
          "--out",
          out.string(),
          "--domain-id",
          std::to_string(domain),
          "--partition",
          partition,
          "--duration",
          std::to_string(duration),
          "-q"};
}

constexpr double kStale = 3.0;  // ReadStatus::kStale, as the follower reports it

TEST(MultiProcess, TypedDataCrossIntactAndBothSidesSummarise) {
  const fs::path out = Temp("intact");
  const std::string part = Partition("intact");
  RsoiProcess robot(Args("two_process.json", "robot", out / "robot", 41, part, 2.5), out / "robot.log");
  RsoiProcess vision(Args("two_process.json", "vision", out / "vision", 41, part, 2.5), out / "vision.log");
  ASSERT_EQ(vision.Wait(), 0) << Slurp(out / "vision.log");
  ASSERT_EQ(robot.Wait(), 0) << Slurp(out / "robot.log");

  const json r = Summary(out / "robot");
  const json v = Summary(out / "vision");
  EXPECT_EQ(r["process"], "robot");
  EXPECT_EQ(v["process"], "vision");
  EXPECT_EQ(r["dds"]["domain_id"], 41);
  EXPECT_EQ(r["dds"]["partition"], part);
  ASSERT_EQ(r["instances"].size(), 3u);  // arm and two logs: nothing of the vision side
  ASSERT_EQ(v["instances"].size(), 1u);
  const json& wc = Connection(v, "arm.target");
  const json& rc = Connection(r, "arm.target");
  EXPECT_EQ(wc["end"], "writer");
  EXPECT_EQ(rc["end"], "reader");
  EXPECT_GT(wc["samples"].get<int>(), 500);
  EXPECT_GT(rc["read"].get<int>(), 100);
  EXPECT_EQ(wc["drops"], 0);

  // The relay (unconnected) writes x = its sequence number, y = 0, z = 0 (its input's kNoData):
  // every position the arm took must be exactly such a value, and they only grow.
  const CsvTable pos(out / "robot" / "arm_position.csv");
  ASSERT_GT(pos.rows(), 100u);
  double last = 0;
  std::size_t moved = 0;
  for (std::size_t i = 0; i < pos.rows(); ++i) {
    const double x = pos.At(i, "value.x");
    EXPECT_EQ(x, std::floor(x)) << "row " << i;
    EXPECT_EQ(pos.At(i, "value.y"), 0.0);
    EXPECT_EQ(pos.At(i, "value.z"), 0.0);
    EXPECT_GE(x, last) << "row " << i;
    moved += x > last ? 1 : 0;
    last = x;
  }
  EXPECT_GT(moved, 100u);
}

// The consumer's process ticks at 30 Hz only; polled from that tick (one step a tick), a 1 kHz
// queue lost about 97 % of the samples whatever its depth. It wakes on each arrival instead and takes every
// sample: the recorded values are the counter's, without a gap, and the reader counts none lost.
TEST(MultiProcess, AnOnInputInstanceWakesOnArrivalAndConsumesEverySampleOfA1kHzQueue) {
  const fs::path out = Temp("arrival");
  const std::string part = Partition("arrival");
  RsoiProcess vision(Args("arrival.json", "vision", out / "vision", 46, part, 6.0), out / "vision.log");
  // The consumer runs before the counter starts: samples that arrive while its process is still
  // setting up would fill the reader's 16 places before anyone takes them (and count as lost).
  Sleep(2.0);
  RsoiProcess robot(Args("arrival.json", "robot", out / "robot", 46, part, 2.0), out / "robot.log");
  ASSERT_EQ(robot.Wait(), 0) << Slurp(out / "robot.log");
  ASSERT_EQ(vision.Wait(), 0) << Slurp(out / "vision.log");

  const json r = Summary(out / "robot");
  const json v = Summary(out / "vision");
  const json& wc = Connection(r, "consumer.in");
  const json& rc = Connection(v, "consumer.in");
  EXPECT_GT(wc["samples"].get<int>(), 1000);
  EXPECT_EQ(rc["lost"], 0);
  EXPECT_EQ(rc["overwritten"], 0);
  bool arrival_group = false;
  for (const auto& g : v["rate_groups"]) {
    if (g.value("trigger", "") == "arrival") {
      arrival_group = true;
      EXPECT_EQ(g["members"], json::array({"consumer", "log"}));
    }
  }
  EXPECT_TRUE(arrival_group) << v["rate_groups"].dump();

  // Every counter value from the first one that arrived to the last one written, once, in order.
  const CsvTable got(out / "vision" / "consumed.csv");
  ASSERT_GT(got.rows(), 1000u);
  const double first = got.At(0, "value.x");
  for (std::size_t i = 0; i < got.rows(); ++i) {
    ASSERT_EQ(got.At(i, "value.x"), first + static_cast<double>(i)) << "row " << i;
  }
  EXPECT_EQ(got.At(got.rows() - 1, "value.x"), wc["samples"].get<double>());
  EXPECT_EQ(rc["read"].get<std::size_t>(), got.rows());
}

TEST(MultiProcess, KillingThePeerMakesInputsStaleTheArmHoldsAndARestartResumes) {
  const fs::path out = Temp("kill");
  const std::string part = Partition("kill");
  RsoiProcess robot(Args("two_process.json", "robot", out / "robot", 42, part, 6.0), out / "robot.log");
  {
    RsoiProcess vision(Args("two_process.json", "vision", out / "vision1", 42, part, 30.0), out / "vision1.log");
    // Both configuring (then they wait for each other, and start), then 2 s of flow.
    ASSERT_TRUE(rsoi::testing::WaitFor(out / "vision1", 30.0) && rsoi::testing::WaitFor(out / "robot", 30.0));
    Sleep(2.0);
    vision.Signal(SIGKILL);  // no goodbye: only deadline and liveliness tell the robot
    EXPECT_EQ(vision.Wait(), 128 + SIGKILL);
  }
  Sleep(1.0);
  RsoiProcess again(Args("two_process.json", "vision", out / "vision2", 42, part, 1.5), out / "vision2.log");
  EXPECT_EQ(again.Wait(), 0) << Slurp(out / "vision2.log");
  EXPECT_EQ(robot.Wait(), 0) << Slurp(out / "robot.log");

  const json r = Summary(out / "robot");
  EXPECT_EQ(r["stop_reason"], "completed");
  for (const auto& inst : r["instances"]) {
    EXPECT_EQ(inst["errors"], 0) << inst["id"];
  }
  const json& c = Connection(r, "arm.target");
  EXPECT_GE(c["stale_events"].get<int>(), 2);  // after the kill, and after the second vision ended
  EXPECT_GE(c["peers_lost"].get<int>(), 1);
  EXPECT_GE(c["deadline_missed"].get<int>(), 1);

  // The arm's status over time: flowing, then stale and holding, then flowing again.
  const CsvTable status(out / "robot" / "arm_status.csv");
  const CsvTable pos(out / "robot" / "arm_position.csv");
  ASSERT_EQ(status.rows(), pos.rows());
  enum Phase { kBefore, kFlow1, kHeld, kFlow2 } phase = kBefore;
  double held_at = 0;
  for (std::size_t i = 0; i < status.rows(); ++i) {
    const bool hold = status.At(i, "value.z") == 1.0;
    const double st = status.At(i, "value.x");
    if (phase == kBefore && !hold) phase = kFlow1;
    if (phase == kFlow1 && hold) {
      EXPECT_EQ(st, kStale) << "row " << i << ": the arm holds because its input is stale";
      phase = kHeld;
      held_at = pos.At(i, "value.x");
    }
    if (phase == kHeld && hold) {
      EXPECT_EQ(pos.At(i, "value.x"), held_at) << "row " << i << ": a holding arm does not move";
    }
    if (phase == kHeld && !hold) phase = kFlow2;
  }
  EXPECT_EQ(phase, kFlow2) << "expected flow, hold, flow again";
}

TEST(MultiProcess, DifferentPartitionsOrDomainsNeverSeeEachOther) {
  const fs::path out = Temp("isolation");
  const std::string part = Partition("isolation");
  // Same domain, other partition; and same partition, other domain. Each waits 1 s for a peer
  // that it cannot hear, then runs alone.
  auto alone = [](std::vector<std::string> args) {
    args.insert(args.end(), {"--wait-peers", "1"});
    return args;
  };
  RsoiProcess robot_a(alone(Args("two_process.json", "robot", out / "robot_a", 43, part + ".a", 2.0)),
                      out / "robot_a.log");
  RsoiProcess vision_a(alone(Args("two_process.json", "vision", out / "vision_a", 43, part + ".b", 2.0)),
                       out / "vision_a.log");
  RsoiProcess robot_b(alone(Args("two_process.json", "robot", out / "robot_b", 44, part, 2.0)), out / "robot_b.log");
  RsoiProcess vision_b(alone(Args("two_process.json", "vision", out / "vision_b", 45, part, 2.0)),
                       out / "vision_b.log");
  for (auto* p : {&robot_a, &vision_a, &robot_b, &vision_b}) {
    EXPECT_EQ(p->Wait(), 0);
  }
  for (const char* robot : {"robot_a", "robot_b"}) {
    const json summary = Summary(out / robot);
    const json& c = Connection(summary, "arm.target");
    EXPECT_EQ(summary["peers"]["missing"], json::array({"vision"})) << robot;
    EXPECT_EQ(c["read"], 0) << robot;
    EXPECT_EQ(c["matched_writers"], 0) << robot;
  }
  for (const char* vision : {"vision_a", "vision_b"}) {
    const json summary = Summary(out / vision);
    const json& c = Connection(summary, "arm.target");
    EXPECT_GT(c["samples"].get<int>(), 0) << vision;
    EXPECT_EQ(c["matched_readers"], 0) << vision;
  }
}

TEST(MultiProcess, AModeCommandFromTheConsoleSwitchesEveryProcessAndIsAcknowledgedOnce) {
  const fs::path out = Temp("modes");
  const std::string part = Partition("modes");
  RsoiProcess robot(Args("three_process_modes.json", "robot", out / "robot", 46, part, 3.0), out / "robot.log");
  RsoiProcess vision(Args("three_process_modes.json", "vision", out / "vision", 46, part, 3.0), out / "vision.log");
  RsoiProcess console(Args("three_process_modes.json", "console", out / "console", 46, part, 3.0), out / "console.log");
  for (auto* p : {&robot, &vision, &console}) {
    EXPECT_EQ(p->Wait(), 0);
  }

  for (const char* proc : {"robot", "vision", "console"}) {
    const json s = Summary(out / proc);
    EXPECT_EQ(s["mode"], "palpation") << proc;
    ASSERT_EQ(s["mode_changes"].size(), 1u) << proc;
    EXPECT_EQ(s["mode_changes"][0]["request_id"], 7) << proc;
    EXPECT_TRUE(s["mode_changes"][0]["success"].get<bool>()) << proc;
  }
  EXPECT_EQ(Summary(out / "robot")["mode_changes"][0]["activated"], json::array({"palpation_arm"}));
  EXPECT_EQ(Summary(out / "vision")["mode_changes"][0]["activated"], json::array({"palpation_command"}));
  // One deployment-wide ModeAck: request 7, success, two instances activated (one per process).
  const CsvTable acks(out / "console" / "acks.csv");
  ASSERT_EQ(acks.rows(), 1u);
  EXPECT_EQ(acks.At(0, "value.x"), 7.0);
  EXPECT_EQ(acks.At(0, "value.y"), 1.0);
  EXPECT_EQ(acks.At(0, "value.z"), 2.0);
}

TEST(MultiProcess, OneProcessOverDdsWritesTheSameCsvAsIntra) {
  // The same graph with "transport": "dds" inside one process, on the sim clock.
  const fs::path out = Temp("same_csv");
  RsoiProcess intra({"manifests/hello.json", "--out", (out / "intra").string(), "-q"}, out / "intra.log");
  ASSERT_EQ(intra.Wait(), 0) << Slurp(out / "intra.log");
  RsoiProcess dds({kDir + "hello_dds.json", "--out", (out / "dds").string(), "--domain-id", "50", "--partition",
                   Partition("same_csv"), "-q"},
                  out / "dds.log");
  ASSERT_EQ(dds.Wait(), 0) << Slurp(out / "dds.log");
  for (const char* f : {"signal.csv", "force.csv"}) {
    const std::string a = Slurp(out / "intra" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, Slurp(out / "dds" / f)) << f;
  }
  const json s = Summary(out / "dds");
  EXPECT_EQ(Connection(s, "recorder.in")["end"], "both");
  EXPECT_EQ(Connection(s, "recorder.in")["read"], 2000);
}

TEST(MultiProcess, ACriticalFaultInOneProcessPutsEveryLocalInstanceInItsSafeStateAndExitsThree) {
  // The other process's instance is a hole in this process's list of instances: the critical stop
  // must reach every local instance and skip the rest (it crashed with SIGSEGV here before).
  const fs::path out = Temp("split_critical");
  // Alone, without waiting for the vision process (--wait-peers 0).
  std::vector<std::string> args = Args("split_critical.json", "robot", out, 47, Partition("split_critical"), 2.0);
  args.insert(args.end(), {"--wait-peers", "0"});
  RsoiProcess robot(args, out / "robot.log");
  EXPECT_EQ(robot.Wait(), 3) << Slurp(out / "robot.log");
  const json s = Summary(out);
  EXPECT_EQ(s["process"], "robot");
  EXPECT_EQ(s["stop_reason"], "critical instance 'arm_driver' failed: OnStep: injected fault after 100 steps");
  ASSERT_EQ(s["instances"].size(), 3u);  // the robot's three, nothing of the vision side
  for (const json& i : s["instances"]) {
    EXPECT_GE(i["safe_states"].get<int>(), 1) << i["id"] << " was not put in its safe state";
  }
  EXPECT_EQ(s["instances"][0]["state"], "error");
  EXPECT_TRUE(fs::exists(out / "arm_position.csv"));
}

TEST(MultiProcess, RunWithoutProcessRefusesASplitManifestWithAHint) {
  const fs::path out = Temp("refuse");
  RsoiProcess all({kDir + "two_process.json", "--out", out.string(), "-q"}, out / "all.log");
  EXPECT_EQ(all.Wait(), 1);
  EXPECT_NE(Slurp(out / "all.log")
                .find("start one rsoi per process: rsoi run " + kDir + "two_process.json --process vision; rsoi run " +
                      kDir + "two_process.json --process robot"),
            std::string::npos)
      << Slurp(out / "all.log");
}

TEST(MultiProcess, AnUnknownProcessNameIsRefusedWithTheNearestOne) {
  const fs::path out = Temp("unknown_process");
  RsoiProcess p({kDir + "two_process.json", "--process", "robto", "--out", out.string(), "-q"}, out / "p.log");
  EXPECT_EQ(p.Wait(), 1);
  EXPECT_EQ(Slurp(out / "p.log"), kDir +
                                      "two_process.json: --process \"robto\" names no process of this manifest "
                                      "(did you mean \"robot\"?) (processes: \"vision\", \"robot\")\n");
}

TEST(MultiProcess, SplitDeploymentsOnTheSimClockAreRefused) {
  const fs::path out = Temp("sim_split");
  std::ifstream in(kDir + "two_process.json");
  json m = json::parse(in);
  m["clock"] = "sim";
  const fs::path manifest = out / "sim_split.json";
  std::ofstream(manifest) << m.dump(2);
  RsoiProcess p({manifest.string(), "--process", "robot", "--out", (out / "run").string(), "-q"}, out / "p.log");
  EXPECT_EQ(p.Wait(), 1);
  EXPECT_NE(Slurp(out / "p.log").find("/clock: a deployment split over processes needs \"clock\": \"real\""),
            std::string::npos)
      << Slurp(out / "p.log");
}

TEST(MultiProcess, SigtermStopsAProcessCleanlyWithItsSummary) {
  const fs::path out = Temp("sigterm");
  std::vector<std::string> args = Args("two_process.json", "robot", out / "robot", 47, Partition("sigterm"), 30.0);
  args.insert(args.end(), {"--wait-peers", "0"});
  RsoiProcess robot(args, out / "robot.log");
  ASSERT_TRUE(rsoi::testing::WaitFor(out / "robot", 30.0)) << Slurp(out / "robot.log");
  Sleep(0.5);
  robot.Signal(SIGTERM);
  EXPECT_EQ(robot.Wait(), 143);
  EXPECT_EQ(Summary(out / "robot")["stop_reason"], "terminated (SIGTERM)");
  EXPECT_EQ(Summary(out / "robot")["exit_code"], 143);
}

TEST(MultiProcess, AProcessWaitsForItsPeersBeforeItsClockStarts) {
  // The vision process starts 2 s after the robot: the robot waits (configured and active, its
  // clock not running), so both runs cover the same time and the vision side reads from the first
  // samples on.
  const fs::path out = Temp("barrier");
  const std::string part = Partition("barrier");
  RsoiProcess robot(Args("two_process.json", "robot", out / "robot", 51, part, 2.0), out / "robot.log");
  Sleep(2.0);
  RsoiProcess vision(Args("two_process.json", "vision", out / "vision", 51, part, 2.0), out / "vision.log");
  ASSERT_EQ(vision.Wait(), 0) << Slurp(out / "vision.log");
  ASSERT_EQ(robot.Wait(), 0) << Slurp(out / "robot.log");
  const json r = Summary(out / "robot");
  const json v = Summary(out / "vision");
  EXPECT_EQ(r["peers"]["waited_for"], json::array({"vision"}));
  EXPECT_EQ(r["peers"]["ready"], json::array({"vision"}));
  EXPECT_EQ(r["peers"]["missing"], json::array());
  EXPECT_GT(r["peers"]["waited_s"].get<double>(), 1.0);
  EXPECT_EQ(v["peers"]["ready"], json::array({"robot"}));  // transient-local: heard though announced first
  EXPECT_LT(v["peers"]["waited_s"].get<double>(), 1.0);
  // The robot's arm followed the vision side's relay (a new sample on most of its steps; fewer
  // when the machine is loaded): without the wait its 2 s would have been over before the vision
  // process started, and it would have read nothing.
  int steps = 0;
  for (const auto& inst : r["instances"]) {
    if (inst["id"] == "arm") steps = inst["steps"].get<int>();
  }
  EXPECT_GT(steps, 100);
  EXPECT_GT(Connection(r, "arm.target")["read"].get<int>(), steps / 4);
}

TEST(MultiProcess, AProcessWhosePeersNeverComeStartsAfterTheWaitAndSaysWho) {
  const fs::path out = Temp("barrier_timeout");
  std::vector<std::string> args =
      Args("two_process.json", "robot", out / "robot", 52, Partition("barrier_timeout"), 0.5);
  args.insert(args.end(), {"--wait-peers", "1"});
  RsoiProcess robot(args, out / "robot.log");
  ASSERT_EQ(robot.Wait(), 0) << Slurp(out / "robot.log");
  const json r = Summary(out / "robot");
  EXPECT_EQ(r["peers"]["missing"], json::array({"vision"}));
  EXPECT_EQ(r["peers"]["timeout_s"], 1.0);
  EXPECT_NE(Slurp(out / "robot.log")
                .find("no word from process(es) \"vision\" within 1 s (--wait-peers); starting without them"),
            std::string::npos)
      << Slurp(out / "robot.log");
  EXPECT_EQ(r["stop_reason"], "completed");
}

TEST(MultiProcess, AHostilePeerSendingNaNAndInfinitiesNeverMovesTheArm) {
  // A participant of our own on the robot's command topic, with the type and QoS the robot
  // expects: first 1 s of valid targets (x = 0.25; the arm must follow, or the test could not
  // fail), then 1 s of structurally valid samples holding NaN and infinities, stamped far in the
  // future. The robot drops each of them (counted, logged once), and its arm, left without fresh
  // data, holds at 0.25.
  using namespace rsoi::framework;
  const fs::path out = Temp("hostile");
  const std::string part = Partition("hostile");
  std::vector<std::string> args = Args("two_process.json", "robot", out / "robot", 57, part, 4.0);
  args.insert(args.end(), {"--wait-peers", "0"});
  RsoiProcess robot(args, out / "robot.log");
  QosDecl qos;  // what two_process.json declares: reliable, deadline 50 ms, lease 0.5 s
  qos.writer.deadline_s = qos.reader.deadline_s = 0.05;
  qos.writer.liveliness_lease_s = qos.reader.liveliness_lease_s = 0.5;
  auto t = CreateDdsTransport(57, part, Handoff::kInline);
  auto w = t->CreateWriter("rsoi/command/out", "rsoi.msg.Vector3", 1, qos);
  for (int i = 0; i < 1000 && w->stats().matched == 0; ++i) Sleep(0.01);
  ASSERT_GT(w->stats().matched, 0u) << Slurp(out / "robot.log");
  rsoi::msg::Vector3 v;
  std::uint64_t seq = 0;
  for (int i = 0; i < 1000; ++i, Sleep(0.001)) {
    v.header.seq = ++seq;
    v.value = {0.25, 0.0, 0.0};
    w->Push(&v, 0);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  int hostile = 0;
  for (int i = 0; i < 1000; ++i, Sleep(0.001)) {
    v.header.seq = ++seq;
    v.header.stamp_ns = std::numeric_limits<std::int64_t>::max() / 2;  // ~146 years ahead
    v.value = Eigen::Vector3d(nan, i % 2 == 0 ? inf : 0.25, i % 3 == 0 ? -inf : 0.0);
    w->Push(&v, 0);
    ++hostile;
  }
  ASSERT_EQ(robot.Wait(), 0) << Slurp(out / "robot.log");

  const json r = Summary(out / "robot");
  const json& c = Connection(r, "arm.target");
  EXPECT_GE(c["read"].get<int>(), 100) << "the valid targets were followed";
  // The 500 Hz arm takes the newest sample of its `latest` input: of the 1 kHz stream about one in
  // two is taken (and dropped as hostile), the others are overwritten unread (counted as lost).
  EXPECT_GE(c["rejected"].get<int>(), hostile / 10) << "the hostile samples are dropped and counted";
  const std::string log = Slurp(out / "robot.log");
  const std::string said =
      "dds topic 'rsoi/command/out': a sample was dropped: Vector3.value.x is NaN (values written by instances "
      "are finite: the sender is broken or hostile)";
  EXPECT_NE(log.find(said), std::string::npos) << log;
  EXPECT_EQ(log.find("a sample was dropped", log.find(said) + said.size()), std::string::npos)
      << "logged once: " << log;
  // The arm followed to 0.25, and from then on never took a non-finite value and held there.
  const CsvTable pos(out / "robot" / "arm_position.csv");
  ASSERT_GT(pos.rows(), 100u);
  bool reached = false;
  for (std::size_t i = 0; i < pos.rows(); ++i) {
    for (const char* f : {"value.x", "value.y", "value.z"}) EXPECT_TRUE(std::isfinite(pos.At(i, f))) << "row " << i;
    if (reached) {
      EXPECT_EQ(pos.At(i, "value.x"), 0.25) << "row " << i;
      EXPECT_EQ(pos.At(i, "value.y"), 0.0) << "row " << i;
      EXPECT_EQ(pos.At(i, "value.z"), 0.0) << "row " << i;
    }
    reached = reached || pos.At(i, "value.x") == 0.25;
  }
  EXPECT_TRUE(reached);
}

// Large values between two processes through the transport itself: a forked writer process and
// this one reading.
TEST(MultiProcess, HundredThousandPointCloudAndA1280x768StereoPairCrossIntact) {
  using namespace rsoi::framework;
  using namespace rsoi::framework::dds::testing;  // NOLINT
  const std::string part = Partition("large");
  QosDecl qos;  // reliable, transient-local: the reader may join after the write
  qos.writer.durability = qos.reader.durability = Durability::kTransientLocal;
  const pid_t writer = fork();
  if (writer == 0) {
    auto t = CreateDdsTransport(48, part);
    auto wc = t->CreateWriter("large/cloud", "rsoi.msg.PointCloud", 1, qos);
    auto ws = t->CreateWriter("large/stereo", "rsoi.msg.StereoImage", 1, qos);
    const rsoi::msg::PointCloud cloud = MakeCloud(100'000, true);
    const rsoi::msg::StereoImage pair{Head(3), MakeImage(1280, 768, 1), MakeImage(1280, 768, 2)};
    wc->Push(&cloud, 0);
    ws->Push(&pair, 0);
    pause();  // keeps the samples available until killed
    _exit(0);
  }
  auto t = CreateDdsTransport(48, part);
  auto rc = t->CreateReader("large/cloud", "rsoi.msg.PointCloud", 1, qos);
  auto rs = t->CreateReader("large/stereo", "rsoi.msg.StereoImage", 1, qos);
  rsoi::TimeNs now = 0;
  rc->SetClock(&now);
  rs->SetClock(&now);
  rsoi::msg::PointCloud cloud;
  rsoi::msg::StereoImage pair;
  rsoi::detail::SampleInfo info;
  bool got_cloud = false;
  bool got_pair = false;
  for (int i = 0; i < 1000 && !(got_cloud && got_pair); ++i) {  // hang guard: 10 s
    got_cloud = got_cloud || rc->Pop(&cloud, &info);
    got_pair = got_pair || rs->Pop(&pair, &info);
    Sleep(0.01);
  }
  kill(writer, SIGKILL);
  waitpid(writer, nullptr, 0);
  ASSERT_TRUE(got_cloud);
  ASSERT_TRUE(got_pair);
  EXPECT_TRUE(Same(cloud, MakeCloud(100'000, true)));
  EXPECT_TRUE(Same(pair, rsoi::msg::StereoImage{Head(3), MakeImage(1280, 768, 1), MakeImage(1280, 768, 2)}));
}

}  // namespace
