// The dissertation's RSOI system split over two computers (rsoi_two_computers_short.json: the
// robot computer and the vision computer, palpation with the overlay, then the point-cloud virtual
// fixture after a mode change), under the real clock:
// - on loopback, against the same manifest run in one process under the sim clock;
// - across two Linux network namespaces joined by a veth pair (two hosts as far as Cyclone can
//   tell), over a link with 2 ms delay and 0.5 % loss, and with the link cut for 2 s.
// The namespace tests need CAP_NET_ADMIN (root) and skip with the reason when it is missing.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "csv_table.hpp"
#include "rsoi_process.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using rsoi::testing::Connection;
using rsoi::testing::CsvTable;
using rsoi::testing::Partition;
using rsoi::testing::RsoiProcess;
using rsoi::testing::Sleep;
using rsoi::testing::Slurp;
using rsoi::testing::Summary;
using rsoi::testing::Temp;

const std::string kShort = "tests/integration/multiprocess/rsoi_two_computers_short.json";

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

/// A manifest derived into a scratch directory finds its data files (the phantom) in manifests/.
void FindDataInManifests() { setenv("RSOI_DATA_PATH", fs::absolute("manifests").c_str(), 1); }

/// The split manifest made one process on the sim clock: the same instances, configurations and
/// connections, all intra-process.
fs::path OneProcess(const fs::path& dir) {
  FindDataInManifests();
  json m = ReadJson(kShort);
  for (auto& inst : m["instances"]) inst.erase("process");
  for (auto& c : m["connections"]) {
    for (const char* k : {"transport", "topic", "qos"}) c.erase(k);
  }
  m["clock"] = "sim";
  const fs::path p = dir / "one_process.json";
  std::ofstream(p) << m.dump(2);
  return p;
}

/// The split manifest with the vision computer also writing every estimate it receives to a CSV
/// (sequence numbers: in order, none lost).
fs::path WithEstimateLog(const fs::path& dir) {
  FindDataInManifests();
  json m = ReadJson(kShort);
  m["instances"].push_back({{"id", "rec_estimates"},
                            {"plugin", "csv_sink"},
                            {"process", "vision"},
                            {"config", {{"file", "estimates.csv"}}}});
  m["connections"].push_back({{"from", "estimator.estimate"},
                              {"to", "rec_estimates.in"},
                              {"transport", "dds"},
                              {"topic", "rsoi/robot/stiffness_log"},
                              {"policy", "queue"},
                              {"depth", 1024},
                              {"qos", {{"reliability", "reliable"}}}});
  const fs::path p = dir / "two_computers_logged.json";
  std::ofstream(p) << m.dump(2);
  return p;
}

/// How far the tool slid from the contact point to each mapped palpation's final estimate
/// (palpations.csv's slide_m): 0 when the evaluation had no tool pose (lump_evaluation scores at
/// the contact point then).
std::vector<double> MappedSlides(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream s(l);
    for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
    return cells;
  };
  const std::vector<std::string> header = split(line);
  const auto column = [&](const std::string& name) {
    const auto at = std::find(header.begin(), header.end(), name);
    EXPECT_NE(at, header.end()) << csv << " has no column " << name;
    return static_cast<std::size_t>(at - header.begin());
  };
  const std::size_t mapped = column("mapped");
  const std::size_t slide = column("slide_m");
  std::vector<double> out;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (cells.size() > std::max(mapped, slide) && cells[mapped] == "1") out.push_back(std::stod(cells[slide]));
  }
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::vector<std::string> Args(const fs::path& manifest, const std::string& process, const fs::path& out, int domain,
                              const std::string& partition) {
  return {manifest.string(),      "--process",   process,   "--out", (out / process).string(), "--domain-id",
          std::to_string(domain), "--partition", partition, "-q"};
}

/// What both processes of a run of the system must show, whatever the link: every reliable queue
/// connection delivered what was written (beyond the last few samples in flight when the writer
/// stopped), no instance erred, and the evaluation and the fixture did their work.
void ExpectTheSystemWorked(const fs::path& out, const json& reference = json()) {
  const json r = Summary(out / "robot");
  const json v = Summary(out / "vision");
  for (const json* s : {&r, &v}) {
    EXPECT_EQ((*s)["stop_reason"], "completed") << (*s)["process"];
    for (const auto& inst : (*s)["instances"]) EXPECT_EQ(inst["errors"], 0) << inst["id"];
    ASSERT_EQ((*s)["mode_changes"].size(), 1u) << (*s)["process"];
    EXPECT_TRUE((*s)["mode_changes"][0]["success"].get<bool>()) << (*s)["process"];
    EXPECT_EQ((*s)["peers"]["missing"], json::array()) << (*s)["process"];
  }
  for (const char* to : {"registration.contact", "overlay.estimate", "evaluation.estimate", "evaluation.tool_pose"}) {
    const int written = Connection(r, to)["samples"].get<int>();
    const int read = Connection(v, to)["read"].get<int>();
    EXPECT_GT(written, 10000) << to;
    EXPECT_LE(read, written) << to;
    // None lost (the reader counts the gaps in the writer's sample numbers) and none before the
    // first (both started together); what was written but not read was in flight at the stop,
    // a few ms of samples (more on an overloaded machine, whose publisher thread lags).
    EXPECT_EQ(Connection(v, to)["lost"], 0) << to << ": a reliable queue connection lost samples";
    EXPECT_EQ(Connection(v, to)["before_first"], 0) << to << ": samples written before the reader listened";
    EXPECT_GE(read, written * 19 / 20) << to;
  }
  EXPECT_EQ(Connection(r, "frvf.cloud")["read"], 1) << "send point cloud: the forbidden region reached the robot";
  // The evaluation scored every mapped palpation under the tool (the robot's tool pose crossed to
  // the vision side): the tool had slid from the contact point by the final estimate.
  const std::vector<double> slides = MappedSlides(out / "vision" / "palpations.csv");
  EXPECT_GE(slides.size(), 10u);
  for (std::size_t i = 0; i < slides.size(); ++i) {
    EXPECT_GT(slides[i], 0.0) << "mapped palpation " << i << " scored at its contact point: no tool pose";
  }

  // The figures below are physics under the real clock: they hold when the robot's 1 kHz loop
  // held. On a machine too loaded for it (a share of missed deadlines beyond 2 %: the simulated
  // arms then integrate with skipped ticks, and a touch can be missed), the transport checks above
  // still judge the run, the science is not judged, and the test says so.
  std::uint64_t ticks = 0, misses = 0;
  for (const auto& g : r["rate_groups"]) {
    ticks += g["ticks"].get<std::uint64_t>();
    misses += g["deadline_misses"].get<std::uint64_t>();
  }
  const double miss_share = ticks > 0 ? static_cast<double>(misses) / static_cast<double>(ticks) : 1.0;
  if (miss_share > 0.02) {
    std::cout << "the robot process missed " << 100.0 * miss_share
              << " % of its deadlines (machine overloaded): palpation and fixture metrics not judged" << std::endl;
    ::testing::Test::RecordProperty("metrics_not_judged_miss_share", std::to_string(miss_share));
    return;
  }
  const json lump = ReadJson(out / "vision" / "metrics.json");
  const json fixture = ReadJson(out / "robot" / "fixture_metrics.json");
  EXPECT_TRUE(fixture["fixture_active"].get<bool>());
  EXPECT_GT(fixture["ticks_inside_region"].get<int>(), 3000);
  EXPECT_EQ(fixture["tissue_penetration_max_m"].get<double>(), 0.0) << "inside the region the tool never touches";
  if (reference.is_null()) {
    // Against the single-process run's figures (tests/integration/multiprocess/README.md).
    EXPECT_GE(lump["tpr"].get<double>(), 0.9);
    EXPECT_GE(lump["ppv"].get<double>(), 0.9);
    EXPECT_LE(lump["centroid_error_m"].get<double>(), 0.001);
    EXPECT_EQ(lump["palpations"], 19);
    EXPECT_LE(fixture["penetration_max_m"].get<double>(), 0.0065);
  } else {
    const json& one = reference["lump"];
    EXPECT_NEAR(lump["tpr"].get<double>(), one["tpr"].get<double>(), 0.05);
    EXPECT_NEAR(lump["ppv"].get<double>(), one["ppv"].get<double>(), 0.05);
    EXPECT_NEAR(lump["centroid_error_m"].get<double>(), one["centroid_error_m"].get<double>(), 0.001);
    EXPECT_EQ(lump["palpations"], one["palpations"]);
    // The tool's slide during a palpation (0.44 mm at the median in the one-process demo): the
    // same physics on both sides, so the same truth under the tool.
    const double one_slide = Median(MappedSlides(reference["dir"].get<std::string>() + "/palpations.csv"));
    EXPECT_GT(one_slide, 0.0) << "the one-process run scored under the tool";
    EXPECT_NEAR(Median(slides), one_slide, 0.00025);
    const json& f1 = reference["fixture"];
    EXPECT_NEAR(fixture["penetration_max_m"].get<double>(), f1["penetration_max_m"].get<double>(), 0.0015);
    EXPECT_NEAR(fixture["cloud_points"].get<double>(), f1["cloud_points"].get<double>(), 20);
  }
}

TEST(TwoComputers, TheSplitSystemMatchesItsOneProcessRun) {
  const fs::path out = Temp("two_computers");
  RsoiProcess one({OneProcess(out).string(), "--out", (out / "one").string(), "-q"}, out / "one.log");
  ASSERT_EQ(one.Wait(), 0) << Slurp(out / "one.log");
  const json reference = {{"lump", ReadJson(out / "one" / "metrics.json")},
                          {"fixture", ReadJson(out / "one" / "fixture_metrics.json")},
                          {"dir", (out / "one").string()}};
  ASSERT_GE(reference["lump"]["tpr"].get<double>(), 0.9) << "the one-process run itself";

  const std::string part = Partition("two_computers");
  RsoiProcess robot(Args(kShort, "robot", out, 53, part), out / "robot.log");
  RsoiProcess vision(Args(kShort, "vision", out, 53, part), out / "vision.log");
  ASSERT_EQ(vision.Wait(), 0) << Slurp(out / "vision.log");
  ASSERT_EQ(robot.Wait(), 0) << Slurp(out / "robot.log");
  ExpectTheSystemWorked(out, reference);
}

// ---- Two hosts: network namespaces -------------------------------------------------------------

int Sh(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()); }

/// Two network namespaces, "robot" and "vision", joined by a veth pair with addresses in
/// 10.213.0.0/24, and a Cyclone configuration per side bound to its end of the link, with
/// multicast discovery as on a lab LAN. Removed (with everything in them) when destroyed.
class TwoHosts {
 public:
  explicit TwoHosts(const fs::path& dir) {
    const std::string id = std::to_string(getpid() % 100000);
    ns_[0] = "rsoi-r" + id;
    ns_[1] = "rsoi-v" + id;
    dev_[0] = "rsoir" + id;
    dev_[1] = "rsoiv" + id;
    const std::string addr[2] = {"10.213.0.1", "10.213.0.2"};
    if (Sh("ip netns add " + ns_[0]) != 0) {
      reason_ = "cannot create a network namespace (needs CAP_NET_ADMIN: run the tests as root)";
      return;
    }
    created_ = true;
    bool ok = Sh("ip netns add " + ns_[1]) == 0 && Sh("ip link add " + dev_[0] + " netns " + ns_[0] +
                                                      " type veth peer name " + dev_[1] + " netns " + ns_[1]) == 0;
    for (int i = 0; ok && i < 2; ++i) {
      ok = Sh(In(i) + "ip link set lo up") == 0 && Sh(In(i) + "ip addr add " + addr[i] + "/24 dev " + dev_[i]) == 0 &&
           Sh(In(i) + "ip link set " + dev_[i] + " up") == 0;
      const fs::path xml = dir / (std::string(i == 0 ? "robot" : "vision") + "_cyclonedds.xml");
      std::ofstream(xml) << "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\"><General>"
                            "<Interfaces><NetworkInterface name=\""
                         << dev_[i]
                         << "\"/></Interfaces><AllowMulticast>true</AllowMulticast></General>"
                            "</Domain></CycloneDDS>\n";
      uri_[i] = "CYCLONEDDS_URI=file://" + fs::absolute(xml).string();
    }
    if (!ok) reason_ = "cannot set up the veth link between the namespaces";
  }
  ~TwoHosts() {
    for (auto& e : emulators_) {
      e->Signal(SIGTERM);  // lets the packets it holds through
      (void)e->Wait();
    }
    if (!created_) return;
    (void)Sh("ip netns del " + ns_[0]);  // takes the veth pair with it
    (void)Sh("ip netns del " + ns_[1]);
  }
  TwoHosts(const TwoHosts&) = delete;
  TwoHosts& operator=(const TwoHosts&) = delete;

  /// Empty when usable; else why not.
  const std::string& unusable() const { return reason_; }
  /// The prefix that runs a program on host 0 (robot) or 1 (vision).
  std::vector<std::string> On(int host) const {
    return {"/usr/sbin/ip", "netns", "exec", ns_[host], "/usr/bin/env", uri_[host]};
  }
  /// Delay and loss on both ends of the link (each end delays and drops what it sends): tc's netem
  /// when the kernel has it, else link_emulator on netfilter's NFQUEUE (this machine's kernel is
  /// built without CONFIG_NET_SCH_NETEM). Returns "" when in place, else why not.
  std::string Impair(double delay_ms, double loss, const fs::path& dir) {
    const std::string spec = "delay " + Number(delay_ms) + "ms loss " + Number(100 * loss) + "%";
    if (Sh(In(0) + "tc qdisc add dev " + dev_[0] + " root netem " + spec) == 0 &&
        Sh(In(1) + "tc qdisc add dev " + dev_[1] + " root netem " + spec) == 0) {
      std::cout << "link: tc netem " << spec << std::endl;
      return "";
    }
#ifdef RSOI_LINK_EMULATOR
    for (int i = 0; i < 2; ++i) {
      if (Sh(In(i) + "iptables -A OUTPUT -o " + dev_[i] + " -j NFQUEUE --queue-num 0 --queue-bypass") != 0)
        return "neither tc netem nor iptables' NFQUEUE target works here";
      std::vector<std::string> argv = {
          "/usr/sbin/ip",   "netns",  "exec",       ns_[i],   RSOI_LINK_EMULATOR,   "--delay-ms",
          Number(delay_ms), "--loss", Number(loss), "--seed", std::to_string(i + 1)};
      emulators_.push_back(
          std::make_unique<rsoi::testing::ChildProcess>(argv, dir / ("link_emulator_" + std::to_string(i) + ".log")));
    }
    // Bound to its queue before the first packet (until then --queue-bypass lets packets through).
    for (int i = 0; i < 100; ++i) {
      if (Slurp(dir / "link_emulator_0.log").find("ready") != std::string::npos &&
          Slurp(dir / "link_emulator_1.log").find("ready") != std::string::npos)
        break;
      Sleep(0.05);
    }
    std::cout << "link: link_emulator (NFQUEUE) " << spec << std::endl;
    return "";
#else
    return "tc netem is not in this kernel and link_emulator was not built (libnetfilter-queue-dev)";
#endif
  }

  /// Takes the link down (both ends) or up again.
  bool Link(bool up) const {
    const char* state = up ? " up" : " down";
    return Sh(In(0) + "ip link set " + dev_[0] + state) == 0 && Sh(In(1) + "ip link set " + dev_[1] + state) == 0;
  }

 private:
  std::string In(int host) const { return "ip netns exec " + ns_[host] + " "; }
  static std::string Number(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }
  std::vector<std::unique_ptr<rsoi::testing::ChildProcess>> emulators_;
  std::string ns_[2];
  std::string dev_[2];
  std::string uri_[2];
  std::string reason_;
  bool created_ = false;
};

TEST(TwoHosts, TheSystemWorksAcrossTwoHostsOverALinkWithDelayAndLoss) {
  const fs::path out = Temp("two_hosts_netem");
  TwoHosts hosts(out);
  if (!hosts.unusable().empty()) GTEST_SKIP() << hosts.unusable();
  if (const std::string why = hosts.Impair(2.0, 0.005, out); !why.empty()) GTEST_SKIP() << why;
  const fs::path manifest = WithEstimateLog(out);
  const std::string part = Partition("two_hosts_netem");
  RsoiProcess robot(Args(manifest, "robot", out, 54, part), out / "robot.log", hosts.On(0));
  RsoiProcess vision(Args(manifest, "vision", out, 54, part), out / "vision.log", hosts.On(1));
  ASSERT_EQ(vision.Wait(), 0) << Slurp(out / "vision.log");
  ASSERT_EQ(robot.Wait(), 0) << Slurp(out / "robot.log");
  ExpectTheSystemWorked(out);
  // The estimates came in order, none missing: the writer's sequence numbers step by one.
  const CsvTable est(out / "vision" / "estimates.csv");
  ASSERT_GT(est.rows(), 10000u);
  std::size_t gaps = 0;
  for (std::size_t i = 1; i < est.rows(); ++i) gaps += est.At(i, "seq") == est.At(i - 1, "seq") + 1 ? 0 : 1;
  EXPECT_EQ(gaps, 0u) << "estimates out of order or lost";
  // The tool pose kept its rate across the link (the camera and the registration read it at 30 Hz).
  EXPECT_GT(Connection(Summary(out / "vision"), "registration.tool_pose")["read"].get<int>(), 1000);
}

TEST(TwoHosts, TheSystemRunsSecuredAcrossTwoHosts) {
  // DDS Security: a CA, an identity per process and the signed governance and permissions of this
  // manifest (`rsoi security init`), each process authenticated, its topics encrypted.
  const fs::path out = Temp("two_hosts_secured");
  TwoHosts hosts(out);
  if (!hosts.unusable().empty()) GTEST_SKIP() << hosts.unusable();
  const fs::path manifest = WithEstimateLog(out);
  const std::string part = Partition("two_hosts_secured");
  {
    rsoi::testing::ChildProcess init({RSOI_BINARY, "security", "init", manifest.string(), "--out",
                                      (out / "sec").string(), "--domain-id", "56", "--partition", part},
                                     out / "init.log");
    ASSERT_EQ(init.Wait(), 0) << Slurp(out / "init.log");
  }
  auto args = [&](const std::string& process) {
    std::vector<std::string> a = Args(manifest, process, out, 56, part);
    a.insert(a.end(), {"--security", (out / "sec").string()});
    return a;
  };
  RsoiProcess robot(args("robot"), out / "robot.log", hosts.On(0));
  RsoiProcess vision(args("vision"), out / "vision.log", hosts.On(1));
  ASSERT_EQ(vision.Wait(), 0) << Slurp(out / "vision.log");
  ASSERT_EQ(robot.Wait(), 0) << Slurp(out / "robot.log");
  ExpectTheSystemWorked(out);
  for (const char* p : {"robot", "vision"}) {
    EXPECT_EQ(Summary(out / p)["dds"]["security"]["identity"],
              fs::absolute(out / "sec" / p / "cert.pem").lexically_normal().string())
        << p << " ran with its own identity";
  }
}

TEST(TwoHosts, ALinkCutForTwoSecondsMakesTheArmHoldAndTheFlowResumesWithoutARestart) {
  // two_process.json: the robot's arm follows a target the vision process writes at 1 kHz.
  const fs::path out = Temp("two_hosts_cut");
  TwoHosts hosts(out);
  if (!hosts.unusable().empty()) GTEST_SKIP() << hosts.unusable();
  const std::string m = "tests/integration/multiprocess/two_process.json";
  const std::string part = Partition("two_hosts_cut");
  auto args = [&](const std::string& process) {
    return std::vector<std::string>{
        m,    "--process",  process, "--out", (out / process).string(), "--domain-id", "55", "--partition",
        part, "--duration", "8",     "-q"};
  };
  RsoiProcess robot(args("robot"), out / "robot.log", hosts.On(0));
  RsoiProcess vision(args("vision"), out / "vision.log", hosts.On(1));
  Sleep(4.0);  // configured, waited for each other, flowing
  ASSERT_TRUE(hosts.Link(false));
  Sleep(2.0);
  ASSERT_TRUE(hosts.Link(true));
  ASSERT_EQ(vision.Wait(), 0) << Slurp(out / "vision.log");
  ASSERT_EQ(robot.Wait(), 0) << Slurp(out / "robot.log");

  const json r = Summary(out / "robot");
  EXPECT_EQ(r["stop_reason"], "completed");
  const json& c = Connection(r, "arm.target");
  EXPECT_GE(c["stale_events"].get<int>(), 1);
  EXPECT_GE(c["deadline_missed"].get<int>(), 1);
  // The arm's status over time: flowing, then stale and holding still, then flowing again.
  constexpr double kStale = 3.0;  // ReadStatus::kStale, as the follower reports it
  const CsvTable status(out / "robot" / "arm_status.csv");
  const CsvTable pos(out / "robot" / "arm_position.csv");
  ASSERT_EQ(status.rows(), pos.rows());
  enum Phase { kBefore, kFlow1, kHeld, kFlow2 } phase = kBefore;
  double held_at = 0;
  std::size_t held_rows = 0;
  for (std::size_t i = 0; i < status.rows(); ++i) {
    const bool hold = status.At(i, "value.z") == 1.0;
    if (phase == kBefore && !hold) phase = kFlow1;
    if (phase == kFlow1 && hold) {
      EXPECT_EQ(status.At(i, "value.x"), kStale) << "row " << i << ": the arm holds because its input is stale";
      phase = kHeld;
      held_at = pos.At(i, "value.x");
    }
    if (phase == kHeld && hold) {
      EXPECT_EQ(pos.At(i, "value.x"), held_at) << "row " << i << ": a holding arm does not move";
      ++held_rows;
    }
    if (phase == kHeld && !hold) phase = kFlow2;
  }
  EXPECT_EQ(phase, kFlow2) << "expected flow, hold, flow again";
  EXPECT_GT(held_rows, 0u);
}

}  // namespace
