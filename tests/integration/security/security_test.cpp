// DDS Security across rsoi processes on loopback (tests/integration/security/secure_split.json):
// the files of `rsoi security init`, a secured robot/vision run, a participant without an
// identity and one without permission, and the certificates rsoi refuses before Cyclone sees
// them. Each test has its own DDS domain and partition; behaviour is checked from the summaries
// (counts), never from wall-clock times. Every refusal has its control: the same participant
// against an unsecured robot gets through.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "rsoi/msg/all.hpp"
#include "transport/dds/dds_transport.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace rsoi::framework;  // NOLINT

const std::string kManifest = "tests/integration/security/secure_split.json";

fs::path Temp(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("rsoi_sec_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string Partition(const std::string& test) { return "test.sec." + test + "." + std::to_string(getpid()); }

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Sleep(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// `rsoi ARGS... --plugin-path <test plugins>` with its output in `log`: the exit code.
class Rsoi : public rsoi::testing::ChildProcess {
 public:
  Rsoi(std::vector<std::string> args, const fs::path& log) : ChildProcess(Argv(std::move(args)), log) {}

 private:
  static std::vector<std::string> Argv(std::vector<std::string> args) {
    const bool manifest = !(args.size() > 1 && args[0] == "security" && args[1] == "sign");
    args.insert(args.begin(), RSOI_BINARY);
    if (manifest) args.insert(args.end(), {"--plugin-path", RSOI_TEST_PLUGIN_DIR});
    return args;
  }
};

int RunToEnd(std::vector<std::string> args, const fs::path& log) { return Rsoi(std::move(args), log).Wait(); }

/// `rsoi security init` for the test manifest on `domain` and `partition`, into `dir`.
void Init(const fs::path& dir, int domain, const std::string& partition, const fs::path& log) {
  ASSERT_EQ(RunToEnd({"security", "init", kManifest, "--out", dir.string(), "--domain-id", std::to_string(domain),
                      "--partition", partition},
                     log),
            0)
      << Slurp(log);
}

std::vector<std::string> RunArgs(const std::string& process, const fs::path& out, int domain,
                                 const std::string& partition, double duration, const fs::path& security) {
  std::vector<std::string> a = {"run",         kManifest,    "--process",   process,
                                "--out",       out.string(), "--domain-id", std::to_string(domain),
                                "--partition", partition,    "--duration",  std::to_string(duration),
                                "-q"};
  if (!security.empty()) a.insert(a.end(), {"--security", security.string()});
  // The manifest's third process (monitor) is started by no test that runs the other two: they do
  // not wait for it (the start barrier's topic is still made, under the permissions).
  a.insert(a.end(), {"--wait-peers", "0"});
  return a;
}

json Summary(const fs::path& out) {
  std::ifstream in(out / "summary.json");
  return json::parse(in);
}

const json& Connection(const json& summary, const std::string& to) {
  for (const auto& c : summary["connections"]) {
    if (c["to"] == to) return c;
  }
  static const json none;
  ADD_FAILURE() << "no connection to " << to;
  return none;
}

TEST(Security, InitWritesTheCaIdentitiesAndPermissionsDerivedFromTheManifest) {
  const fs::path dir = Temp("init");
  Init(dir / "sec", 70, "p.init", dir / "init.log");
  for (const char* f : {"identity_ca.cert.pem", "permissions_ca.cert.pem", "governance.xml", "governance.p7s",
                        "ca/ca.key.pem", "robot/cert.pem", "robot/key.pem", "robot/permissions.p7s",
                        "vision/permissions.p7s", "monitor/permissions.p7s"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / "sec" / f)) << f;
  }
  EXPECT_EQ(fs::status(dir / "sec/robot/key.pem").permissions() & fs::perms::others_read, fs::perms::none);
  const std::string gov = Slurp(dir / "sec/governance.xml");
  EXPECT_NE(gov.find("<id>70</id>"), std::string::npos);
  EXPECT_NE(gov.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(gov.find("<data_protection_kind>ENCRYPT</data_protection_kind>"), std::string::npos);
  // Each process publishes exactly its outputs' topics and subscribes exactly its inputs'.
  const std::string robot = Slurp(dir / "sec/robot/permissions.xml");
  const std::string publish = robot.substr(robot.find("<publish>"), robot.find("</publish>") - robot.find("<publish>"));
  const std::string subscribe =
      robot.substr(robot.find("<subscribe>"), robot.find("</subscribe>") - robot.find("<subscribe>"));
  EXPECT_NE(robot.find("<subject_name>CN=robot,O=RSOI</subject_name>"), std::string::npos) << robot;
  EXPECT_NE(publish.find("<topic>rsoi/robot/measured_cp</topic>"), std::string::npos) << robot;
  EXPECT_EQ(publish.find("servo_cp"), std::string::npos) << robot;
  EXPECT_NE(subscribe.find("<topic>rsoi/robot/servo_cp</topic>"), std::string::npos) << robot;
  EXPECT_EQ(subscribe.find("measured_cp"), std::string::npos) << robot;
  EXPECT_NE(publish.find("<partition>p.init</partition>"), std::string::npos);
  EXPECT_NE(publish.find("<topic>rsoi/runtime/mode_request</topic>"), std::string::npos);
  // Its ROS 2 publication: rt/..., in the default partition (a block without partitions).
  const std::size_t ros2 = robot.find("<topic>rt/robot/arm_status</topic>");
  ASSERT_NE(ros2, std::string::npos) << robot;
  EXPECT_EQ(robot.rfind("<publish>", ros2), robot.rfind("<publish>"));
  EXPECT_EQ(robot.find("<partitions>", ros2), std::string::npos) << robot;
  EXPECT_EQ(Slurp(dir / "sec/vision/permissions.xml").find("rt/"), std::string::npos);
  const std::string monitor = Slurp(dir / "sec/monitor/permissions.xml");
  EXPECT_EQ(monitor.find("servo_cp"), std::string::npos) << monitor;

  // Edited documents no longer verify until re-signed.
  { std::ofstream(dir / "sec/governance.xml", std::ios::app) << "<!-- edited -->\n"; }
  EXPECT_EQ(RunToEnd({"security", "sign", (dir / "sec").string()}, dir / "sign.log"), 0) << Slurp(dir / "sign.log");
  EXPECT_NE(Slurp(dir / "sign.log").find("signed " + (dir / "sec/governance.p7s").string()), std::string::npos)
      << Slurp(dir / "sign.log");
  EXPECT_NE(Slurp(dir / "sec/governance.p7s").find("<!-- edited -->"), std::string::npos);

  // A security section naming a process the manifest does not have.
  json m = json::parse(std::ifstream(kManifest));
  m["security"] = {{"processes", {{"robto", {{"certificate", "robot/cert.pem"}}}}}};
  const fs::path typo = dir / "typo.json";
  std::ofstream(typo) << m.dump(2);
  EXPECT_EQ(RunToEnd({"validate", typo.string()}, dir / "typo.log"), 1);
  EXPECT_NE(
      Slurp(dir / "typo.log")
          .find(typo.string() + ": /security/processes/robto: unknown process \"robto\" (did you mean \"robot\"?); " +
                "processes: \"vision\", \"robot\", \"monitor\"\n"),
      std::string::npos)
      << Slurp(dir / "typo.log");

  // A second init into the same directory would replace the CA under issued identities.
  EXPECT_EQ(RunToEnd({"security", "init", kManifest, "--out", (dir / "sec").string()}, dir / "again.log"), 1);
  EXPECT_NE(Slurp(dir / "again.log").find("ca/ca.key.pem exists: this directory has a CA already"), std::string::npos)
      << Slurp(dir / "again.log");
}

TEST(Security, TheSplitRunsSecuredAcrossTwoProcesses) {
  const fs::path dir = Temp("split");
  const std::string part = Partition("split");
  Init(dir / "sec", 71, part, dir / "init.log");
  Rsoi robot(RunArgs("robot", dir / "robot", 71, part, 4.0, dir / "sec"), dir / "robot.log");
  Rsoi vision(RunArgs("vision", dir / "vision", 71, part, 4.0, dir / "sec"), dir / "vision.log");
  ASSERT_EQ(vision.Wait(), 0) << Slurp(dir / "vision.log");
  ASSERT_EQ(robot.Wait(), 0) << Slurp(dir / "robot.log");
  const json r = Summary(dir / "robot");
  const json v = Summary(dir / "vision");
  EXPECT_EQ(r["dds"]["security"]["identity"], fs::absolute(dir / "sec/robot/cert.pem").lexically_normal().string());
  EXPECT_EQ(v["dds"]["security"]["identity"], fs::absolute(dir / "sec/vision/cert.pem").lexically_normal().string());
  // The mode bus and the ROS 2 participant were made secured too (their topics granted).
  EXPECT_EQ(r["mode"], "follow");
  EXPECT_GT(r["ros2"]["endpoints"][0]["written"].get<int>(), 100);
  EXPECT_EQ(r["ros2"]["endpoints"][0]["write_errors"], 0);
  // Commands reach the robot, its positions reach the vision side (after the handshake).
  EXPECT_GT(Connection(r, "arm.target")["read"].get<int>(), 100);
  EXPECT_GT(Connection(v, "position_log.in")["read"].get<int>(), 100);
}

TEST(Security, ASecuritySectionSecuresTheRunWithoutTheFlagFindingFilesBesideTheManifest) {
  const fs::path dir = Temp("section");
  const std::string part = Partition("section");
  Init(dir / "sec", 77, part, dir / "init.log");
  json m = json::parse(std::ifstream(kManifest));
  m["security"] = json::object();  // every file at its default, beside the manifest
  const fs::path manifest = dir / "sec" / "deployment.json";
  std::ofstream(manifest) << m.dump(2);
  std::vector<std::string> args = RunArgs("robot", dir / "robot", 77, part, 1.0, "");
  args[1] = manifest.string();
  ASSERT_EQ(RunToEnd(args, dir / "robot.log"), 0) << Slurp(dir / "robot.log");
  EXPECT_EQ(Summary(dir / "robot")["dds"]["security"]["identity"],
            fs::absolute(dir / "sec/robot/cert.pem").lexically_normal().string());
}

/// A plain (unauthenticated) participant beside a robot run on `domain`: what it read of the
/// robot's position, and what the robot read of its commands.
struct Intrusion {
  std::uint64_t positions_read = 0;
  std::uint64_t commands_written = 0;
  std::uint64_t robot_read = 0;
};

Intrusion Intrude(const fs::path& dir, int domain, const std::string& part, const fs::path& security) {
  Intrusion got;
  fs::create_directories(dir);
  Rsoi robot(RunArgs("robot", dir / "robot", domain, part, 4.0, security), dir / "robot.log");
  auto t = CreateDdsTransport(domain, part, Handoff::kInline);
  QosDecl reliable;
  reliable.writer.liveliness_lease_s = reliable.reader.liveliness_lease_s = 0.5;
  auto w = t->CreateWriter("rsoi/robot/servo_cp", "rsoi.msg.Vector3", 1, reliable);
  auto r = t->CreateReader("rsoi/robot/measured_cp", "rsoi.msg.Vector3", 1, QosDecl{});
  rsoi::TimeNs now = 0;
  r->SetClock(&now);
  rsoi::msg::Vector3 cmd;
  rsoi::msg::Vector3 pos;
  rsoi::detail::SampleInfo info;
  for (int i = 0; i < 600; ++i) {  // 3 s of commands at 200 Hz while the robot runs
    cmd.value.x() = 0.001 * i;
    w->Push(&cmd, 0);
    while (r->Pop(&pos, &info)) ++got.positions_read;
    Sleep(0.005);
  }
  got.commands_written = w->stats().written;
  EXPECT_EQ(robot.Wait(), 0) << Slurp(dir / "robot.log");
  got.robot_read = Connection(Summary(dir / "robot"), "arm.target")["read"].get<std::uint64_t>();
  return got;
}

TEST(Security, AnUnauthenticatedParticipantCanNeitherReadNorCommandTheRobot) {
  const fs::path dir = Temp("unauth");
  const std::string part = Partition("unauth");
  // The control: the same plain participant against a plain robot reads and commands it.
  const Intrusion open = Intrude(dir / "open", 72, part, "");
  EXPECT_GT(open.positions_read, 50u);
  EXPECT_GT(open.robot_read, 50u);
  Init(dir / "sec", 73, part, dir / "init.log");
  const Intrusion secured = Intrude(dir / "secured", 73, part, dir / "sec");
  EXPECT_GT(secured.commands_written, 500u);  // it wrote, to nobody
  EXPECT_EQ(secured.positions_read, 0u);
  EXPECT_EQ(secured.robot_read, 0u);
}

ParticipantSecurity Identity(const fs::path& sec, const std::string& process) {
  const fs::path s = fs::absolute(sec);
  return {(s / "identity_ca.cert.pem").string(), (s / process / "cert.pem").string(),
          (s / process / "key.pem").string(),    (s / "permissions_ca.cert.pem").string(),
          (s / "governance.p7s").string(),       (s / process / "permissions.p7s").string()};
}

TEST(Security, AnIdentityWithoutPermissionForServoCpCannotWriteIt) {
  const fs::path dir = Temp("perm");
  const std::string part = Partition("perm");
  Init(dir / "sec", 74, part, dir / "init.log");
  const ParticipantSecurity monitor = Identity(dir / "sec", "monitor");
  auto t = CreateDdsTransport(74, part, Handoff::kInline, &monitor);
  // What the monitor may do, it can: read the robot's position.
  EXPECT_NO_THROW((void)t->CreateReader("rsoi/robot/measured_cp", "rsoi.msg.Vector3", 1, QosDecl{}));
  try {
    (void)t->CreateWriter("rsoi/robot/servo_cp", "rsoi.msg.Vector3", 1, QosDecl{});
    ADD_FAILURE() << "the monitor's identity created a servo_cp writer";
  } catch (const std::runtime_error& e) {
    // Cyclone refuses the topic itself: no grant of the monitor names it.
    EXPECT_STREQ(e.what(), "cannot create DDS topic 'rsoi/robot/servo_cp': Not Allowed By Security");
  }
  // Nor a writer of the topic it may read.
  try {
    (void)t->CreateWriter("rsoi/robot/measured_cp", "rsoi.msg.Vector3", 1, QosDecl{});
    ADD_FAILURE() << "the monitor's identity created a measured_cp writer";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cannot create a DDS writer on topic 'rsoi/robot/measured_cp': Not Allowed By Security");
  }
}

TEST(Security, ExpiredForeignAndMissingFilesAreRefusedByRsoiNamingTheFile) {
  const fs::path dir = Temp("refused");
  const std::string part = Partition("refused");
  Init(dir / "sec", 75, part, dir / "init.log");
  const fs::path sec = fs::absolute(dir / "sec");
  const std::string robot_cert = (sec / "robot/cert.pem").string();
  auto refused = [&](const std::string& name) {
    const fs::path log = dir / (name + ".log");
    EXPECT_EQ(RunToEnd(RunArgs("robot", dir / name, 75, part, 1.0, sec), log), 1) << Slurp(log);
    return Slurp(log);
  };

  // A run on a domain or in a partition the documents do not grant.
  std::string log;
  {
    const fs::path dlog = dir / "domain.log";
    EXPECT_EQ(RunToEnd(RunArgs("robot", dir / "domain", 76, part, 1.0, sec), dlog), 1);
    log = Slurp(dlog);
    EXPECT_NE(log.find(kManifest + ": the signed governance " + (sec / "governance.p7s").string() +
                       " has no rule for domain 76 (the run's: --domain-id/--partition, else the manifest's; `rsoi "
                       "security init` with --domain-id/--partition writes documents for them)\n"),
              std::string::npos)
        << log;
    const fs::path plog = dir / "partition.log";
    EXPECT_EQ(RunToEnd(RunArgs("robot", dir / "partition", 75, "wrong.partition", 1.0, sec), plog), 1);
    log = Slurp(plog);
    EXPECT_NE(log.find(kManifest + ": the signed permissions " + (sec / "robot/permissions.p7s").string() +
                       " grant nothing in partition \"wrong.partition\" (the run's"),
              std::string::npos)
        << log;
  }

  // Permissions edited (and re-signed) to drop the robot's servo_cp: Cyclone refuses the reader,
  // rsoi says which grant is missing.
  {
    std::string xml = Slurp(sec / "robot/permissions.xml");
    const std::string topic = "<topic>rsoi/robot/servo_cp</topic>";
    ASSERT_NE(xml.find(topic), std::string::npos);
    xml.erase(xml.find(topic), topic.size());
    std::ofstream(sec / "robot/permissions.xml") << xml;
    ASSERT_EQ(RunToEnd({"security", "sign", sec.string()}, dir / "sign.log"), 0) << Slurp(dir / "sign.log");
    const fs::path elog = dir / "edited_permissions.log";
    EXPECT_EQ(RunToEnd(RunArgs("robot", dir / "edited_permissions", 75, part, 1.0, sec), elog), 1);
    log = Slurp(elog);
    EXPECT_NE(log.find(kManifest + ": /connections/0/topic: cannot create "), std::string::npos) << log;
    EXPECT_NE(log.find("Not Allowed By Security; " + (sec / "robot/permissions.p7s").string() +
                       " grants no subscription of \"rsoi/robot/servo_cp\" in partition \"" + part +
                       "\" on domain 75 (rsoi security init --domain-id/--partition writes permissions for the ones "
                       "this run uses)\n"),
              std::string::npos)
        << log;
  }

  // An identity whose validity ended yesterday (valid from 10 days ago for 9).
  ASSERT_EQ(RunToEnd({"security", "issue", kManifest, "--out", sec.string(), "--process", "robot", "--domain-id", "75",
                      "--partition", part, "--backdate", "10", "--days", "9"},
                     dir / "issue.log"),
            0)
      << Slurp(dir / "issue.log");
  log = refused("expired");
  EXPECT_NE(log.find(kManifest + ": identity certificate " + robot_cert + " expired on "), std::string::npos) << log;

  // An identity of another deployment's CA.
  Init(dir / "other", 75, part, dir / "other.log");
  for (const char* f : {"cert.pem", "key.pem"})
    fs::copy_file(dir / "other/robot" / f, sec / "robot" / f, fs::copy_options::overwrite_existing);
  log = refused("foreign");
  EXPECT_NE(log.find(kManifest + ": identity certificate " + robot_cert + " was not issued by the identity CA " +
                     (sec / "identity_ca.cert.pem").string() + ": its issuer is 'CN=RSOI CA secure_split,O=RSOI', " +
                     "the CA is 'CN=RSOI CA secure_split,O=RSOI' (same name, another key)"),
            std::string::npos)
      << log;

  // A key that is not the certificate's.
  ASSERT_EQ(RunToEnd({"security", "issue", kManifest, "--out", sec.string(), "--process", "robot", "--domain-id", "75",
                      "--partition", part},
                     dir / "reissue.log"),
            0);
  fs::copy_file(sec / "vision/key.pem", sec / "robot/key.pem", fs::copy_options::overwrite_existing);
  log = refused("wrong_key");
  EXPECT_NE(log.find(kManifest + ": private key " + (sec / "robot/key.pem").string() +
                     " is not the key of identity certificate " + robot_cert),
            std::string::npos)
      << log;

  // A file the manifest's security section names, missing: its pointer.
  json m = json::parse(std::ifstream(kManifest));
  m["security"] = {{"governance", "governance_v2.p7s"}};
  const fs::path edited = dir / "secure_split_v2.json";
  std::ofstream(edited) << m.dump(2);
  log = Slurp(dir / "edited.log");
  std::vector<std::string> args = RunArgs("robot", dir / "edited", 75, part, 1.0, sec);
  args[1] = edited.string();
  EXPECT_EQ(RunToEnd(args, dir / "edited.log"), 1);
  log = Slurp(dir / "edited.log");
  EXPECT_NE(log.find(edited.string() + ": /security/governance: the signed governance: no such file: " +
                     (sec / "governance_v2.p7s").string() + " (--security " + sec.string() + ")\n"),
            std::string::npos)
      << log;

  // A missing file.
  fs::remove(sec / "robot/key.pem");
  log = refused("missing");
  EXPECT_NE(
      log.find(kManifest + ": the private key of process \"robot\": no such file: " + (sec / "robot/key.pem").string() +
               " (--security " + sec.string() + ") (the default; `rsoi security init MANIFEST --out DIR` writes it)"),
      std::string::npos)
      << log;
}

/// `rsoi topic ARGS...` with its output in `log` (the topic commands take no --plugin-path).
int Topic(std::vector<std::string> args, const fs::path& log) {
  args.insert(args.begin(), {RSOI_BINARY, "topic"});
  return rsoi::testing::ChildProcess(std::move(args), log).Wait();
}

TEST(Security, TopicHzAndListSeeASecuredDeploymentOnlyWithAnIdentityOfIt) {
  const fs::path dir = Temp("topic");
  const std::string part = Partition("topic");
  Init(dir / "sec", 78, part, dir / "init.log");
  const std::string sec = fs::absolute(dir / "sec").string();
  // The robot, secured, writes its position on rsoi/robot/measured_cp at 500 Hz meanwhile.
  Rsoi robot(RunArgs("robot", dir / "robot", 78, part, 30.0, sec), dir / "robot.log");
  const std::vector<std::string> hz = {"hz", "rsoi/robot/measured_cp", "--domain-id", "78", "--wait", "3", "-n", "2"};
  auto with = [&](std::vector<std::string> a, std::vector<std::string> more) {
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };

  // The monitor's identity (granted the subscription of the position) sees the topic and its rate.
  ASSERT_EQ(Topic(with(hz, {"--security", sec, "--process", "monitor"}), dir / "hz.txt"), 0) << Slurp(dir / "hz.txt");
  const std::string rate = Slurp(dir / "hz.txt");
  const auto at = rate.rfind("average rate: ");
  ASSERT_NE(at, std::string::npos) << rate;
  EXPECT_GT(std::stod(rate.substr(at + 14)), 50.0) << "a 500 Hz writer, however loaded the machine";
  ASSERT_EQ(
      Topic({"list", "--domain-id", "78", "--wait", "3", "--security", sec, "--process", "monitor"}, dir / "list.txt"),
      0)
      << Slurp(dir / "list.txt");
  EXPECT_NE(Slurp(dir / "list.txt").find("rsoi/robot/measured_cp [rsoi.msg.Vector3/1] (DDS, partition " + part + ")"),
            std::string::npos)
      << Slurp(dir / "list.txt");

  // And echo prints its samples (RSOI's own topic: read through the secured DDS transport).
  ASSERT_EQ(Topic({"echo", "rsoi/robot/measured_cp", "-n", "2", "--domain-id", "78", "--wait", "3", "--security", sec,
                   "--process", "monitor"},
                  dir / "echo.txt"),
            0)
      << Slurp(dir / "echo.txt");
  std::istringstream echoed(Slurp(dir / "echo.txt"));
  int samples = 0;
  for (std::string line; std::getline(echoed, line);) {
    if (line.empty() || line[0] != '{') continue;  // Cyclone's own log lines
    EXPECT_TRUE(json::parse(line).contains("value")) << line;
    ++samples;
  }
  EXPECT_EQ(samples, 2) << Slurp(dir / "echo.txt");

  // Without --security nothing of it is seen (while the robot still runs: the same command again
  // with the identity sees it afterwards), and the message says what is missing.
  EXPECT_EQ(Topic(hz, dir / "plain.txt"), 2);
  const std::string unseen = Slurp(dir / "plain.txt");
  EXPECT_NE(unseen.find("error: no topic \"rsoi/robot/measured_cp\" on domain 78 (after 3 s of discovery); no topics "
                        "seen (is the publisher running, on this domain and CYCLONEDDS_URI?) (the topics of a secured "
                        "deployment (DDS Security) are seen only with --security DIR)\n"),
            std::string::npos)
      << unseen;
  EXPECT_EQ(Topic(with(hz, {"--security", sec, "--process", "monitor"}), dir / "again.txt"), 0)
      << Slurp(dir / "again.txt");

  // An identity of the deployment whose permissions grant no subscription of the topic (the
  // robot's: it publishes the position) is refused by Cyclone, and the message names the file.
  EXPECT_EQ(Topic(with(hz, {"--security", sec, "--process", "robot"}), dir / "robot.txt"), 1);
  // (Cyclone may log a line of its own before it.)
  const std::string refused = Slurp(dir / "robot.txt");
  EXPECT_NE(refused.find("error: cannot subscribe to 'rsoi/robot/measured_cp': Not Allowed By Security (" + sec +
                         "/robot/permissions.p7s must grant its subscription)\n"),
            std::string::npos)
      << refused;

  // The choice of identity: none given in a directory of three, one that is not there.
  EXPECT_EQ(Topic(with(hz, {"--security", sec}), dir / "which.txt"), 1);
  EXPECT_EQ(Slurp(dir / "which.txt"), "error: --security " + sec +
                                          ": it holds the identities \"monitor\", \"robot\", \"vision\": choose one "
                                          "with --process\n");
  EXPECT_EQ(Topic(with(hz, {"--security", sec, "--process", "surgeon"}), dir / "surgeon.txt"), 1);
  EXPECT_EQ(Slurp(dir / "surgeon.txt"), "error: --security " + sec +
                                            ": the identity certificate of process \"surgeon\": no such file: " + sec +
                                            "/surgeon/cert.pem (the identities here: \"monitor\", \"robot\", "
                                            "\"vision\")\n");
  // Documents for another domain.
  EXPECT_EQ(Topic({"hz", "rsoi/robot/measured_cp", "--domain-id", "79", "--security", sec, "--process", "monitor"},
                  dir / "domain.txt"),
            1);
  EXPECT_EQ(Slurp(dir / "domain.txt"), "error: --security " + sec + ": the signed governance " + sec +
                                           "/governance.p7s has no rule for domain 79 (the --domain-id given; `rsoi "
                                           "security init --domain-id` writes documents for one)\n");
  // A missing file of the chosen identity.
  fs::remove(dir / "sec" / "monitor" / "key.pem");
  EXPECT_EQ(Topic(with(hz, {"--security", sec, "--process", "monitor"}), dir / "key.txt"), 1);
  EXPECT_EQ(Slurp(dir / "key.txt"), "error: --security " + sec +
                                        ": the private key of process \"monitor\": no such file: " + sec +
                                        "/monitor/key.pem\n");
  robot.Signal(SIGINT);
  EXPECT_EQ(robot.Wait(), 130) << Slurp(dir / "robot.log");
}

}  // namespace
