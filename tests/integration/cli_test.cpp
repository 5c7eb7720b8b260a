// The rsoi binary as users run it: exit codes, artefacts, determinism, signals.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Result {
  int code = -1;
  std::string out;
};

/// Runs `rsoi ARGS` from the source tree; stdout captured, stderr to `err_file`.
Result Rsoi(const std::string& args, const std::string& err_file = "/dev/null") {
  const std::string cmd = std::string(RSOI_BINARY) + " " + args + " 2>" + err_file;
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path Temp(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("rsoi_cli_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

const std::string kTestPlugins = std::string("--plugin-path ") + RSOI_TEST_PLUGIN_DIR;

TEST(Cli, HelloRunsAndTwoRunsGiveByteIdenticalCsv) {
  const fs::path a = Temp("hello_a");
  const fs::path b = Temp("hello_b");
  ASSERT_EQ(Rsoi("run manifests/hello.json -q --out " + a.string()).code, 0);
  ASSERT_EQ(Rsoi("run manifests/hello.json -q --out " + b.string()).code, 0);
  for (const char* f : {"signal.csv", "force.csv"}) {
    const std::string first = Slurp(a / f);
    EXPECT_FALSE(first.empty()) << f;
    EXPECT_EQ(first, Slurp(b / f)) << f << " differs between two runs of the same manifest";
  }
  const json summary = json::parse(Slurp(a / "summary.json"));
  EXPECT_EQ(summary["stop_reason"], "completed");
  EXPECT_EQ(summary["exit_code"], 0);
  EXPECT_EQ(summary["instances"][0]["id"], "source");
  EXPECT_EQ(summary["instances"][0]["steps"], 2000);
  EXPECT_EQ(summary["instances"][0]["rate_hz"], 1000.0);
  EXPECT_EQ(summary["connections"][0]["samples"], 2000);
  EXPECT_EQ(summary["connections"][0]["drops"], 0);
  EXPECT_TRUE(summary["instances"][0]["step_ns"].contains("p99"));
  // 2000 samples plus the header line.
  const std::string csv = Slurp(a / "signal.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2001);
}

TEST(Cli, RunJsonPrintsTheSummaryAndDurationOverridesTheManifest) {
  const Result r = Rsoi("run manifests/hello.json --json --duration 0.5 --out " + Temp("hello_json").string());
  ASSERT_EQ(r.code, 0);
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary["runtime_s"], 0.5);
  EXPECT_EQ(summary["instances"][0]["steps"], 500);
}

TEST(Cli, EveryShippedManifestValidates) {
  for (const auto& e : fs::directory_iterator("manifests")) {
    if (e.path().extension() != ".json") continue;
    const std::string err = Temp("validate_err").string();
    const Result r = Rsoi("validate " + e.path().string(), err);
    EXPECT_EQ(r.code, 0) << e.path() << ": " << Slurp(err);
  }
}

TEST(Cli, ValidateJsonReportsPointerAndMessage) {
  const Result r =
      Rsoi("validate --json --no-default-plugin-path " + kTestPlugins + " tests/manifests/bad/unknown_port_typo.json");
  EXPECT_EQ(r.code, 1);
  const json j = json::parse(r.out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["valid"], false);
  EXPECT_EQ(j[0]["errors"][0]["pointer"], "/connections/0/from");
  EXPECT_NE(j[0]["errors"][0]["message"].get<std::string>().find("did you mean \"out\"?"), std::string::npos);
}

TEST(Cli, ACriticalFaultExitsThreeAndStillWritesTheSummary) {
  const fs::path out = Temp("critical");
  const Result r =
      Rsoi("run tests/integration/manifests/critical_fault.json -q " + kTestPlugins + " --out " + out.string());
  EXPECT_EQ(r.code, 3);
  const json summary = json::parse(Slurp(out / "summary.json"));
  EXPECT_EQ(summary["stop_reason"], "critical instance 'arm_driver' failed: OnStep: injected fault after 20 steps");
  EXPECT_EQ(summary["instances"][0]["state"], "error");
  EXPECT_EQ(summary["instances"][2]["steps"], 21);
}

TEST(Cli, SigintEndsARealClockRunCleanlyWithASummary) {
  const fs::path out = Temp("sigint");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string plugins = RSOI_TEST_PLUGIN_DIR;
    const std::string out_dir = out.string();
    execl(RSOI_BINARY, RSOI_BINARY, "run", "tests/integration/manifests/real_until_stopped.json", "-q", "--plugin-path",
          plugins.c_str(), "--out", out_dir.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until it is running (the output directory appears at start-up), then interrupt it.
  for (int i = 0; i < 200 && !fs::exists(out); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "the runtime catches SIGINT and exits by itself after the clean shutdown";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const json summary = json::parse(Slurp(out / "summary.json"));
  EXPECT_EQ(summary["stop_reason"], "interrupted (SIGINT)");
  EXPECT_EQ(summary["exit_code"], 130);
  EXPECT_GT(summary["instances"][0]["steps"].get<int>(), 0);
  EXPECT_EQ(summary["instances"][1]["state"], "finalized");
}

TEST(Cli, ModeFlagChoosesTheStartModeAndTheScheduleSwitchesIt) {
  const fs::path a = Temp("modes_a");
  ASSERT_EQ(Rsoi("run tests/integration/manifests/modes.json -q " + kTestPlugins + " --out " + a.string()).code, 0);
  json s = json::parse(Slurp(a / "summary.json"));
  EXPECT_EQ(s["mode"], "palpation");
  ASSERT_EQ(s["mode_changes"].size(), 1u);
  EXPECT_EQ(s["mode_changes"][0]["at_s"], 0.2);
  EXPECT_EQ(s["mode_changes"][0]["deactivated"], json::array({"teleop_command"}));
  EXPECT_EQ(s["instances"][0]["steps"], 200);
  EXPECT_EQ(s["instances"][2]["steps"], 500) << "the shared arm runs on untouched";

  const fs::path b = Temp("modes_b");
  ASSERT_EQ(
      Rsoi("run tests/integration/manifests/modes.json -q --mode palpation " + kTestPlugins + " --out " + b.string())
          .code,
      0);
  s = json::parse(Slurp(b / "summary.json"));
  EXPECT_EQ(s["instances"][0]["steps"], 0) << "started in palpation, teleop_command never ran";
  EXPECT_EQ(s["instances"][1]["steps"], 500);

  const std::string err = Temp("modes_err").string();
  EXPECT_EQ(Rsoi("run tests/integration/manifests/modes.json -q --mode palpaton " + kTestPlugins, err).code, 1);
  EXPECT_EQ(Slurp(err),
            "tests/integration/manifests/modes.json: --mode: unknown mode \"palpaton\" (did you mean "
            "\"palpation\"?); modes: \"palpation\", \"teleoperation\"\n");
}

TEST(Cli, GraphPrintsDotAndWritesSvg) {
  const Result dot = Rsoi("graph manifests/hello.json");
  ASSERT_EQ(dot.code, 0);
  EXPECT_NE(dot.out.find("digraph \"hello\""), std::string::npos);
  EXPECT_NE(dot.out.find("\"source\":vector3 -> \"recorder\":in"), std::string::npos);
  const fs::path svg = Temp("graph") += ".svg";
  ASSERT_EQ(Rsoi("graph manifests/hello.json --svg " + svg.string()).code, 0);
  EXPECT_NE(Slurp(svg).find("<svg"), std::string::npos);
}

TEST(Cli, PluginsAndInspectDescribeInstalledPlugins) {
  const Result list = Rsoi("plugins --json");
  ASSERT_EQ(list.code, 0);
  const json j = json::parse(list.out);
  bool found = false;
  for (const auto& p : j["plugins"]) found = found || p["name"] == "signal_source";
  EXPECT_TRUE(found) << "the built plugins are found with no environment variable";
  const Result inspect = Rsoi("inspect signal_source");
  EXPECT_EQ(inspect.code, 0);
  EXPECT_NE(inspect.out.find("load: loads; ABI version 2; compiled-in ports match plugin.json"), std::string::npos);
  EXPECT_NE(inspect.out.find("frequency_hz"), std::string::npos);
}

TEST(Cli, InspectRefusesAPluginBuiltForAnotherAbi) {
  const Result r = Rsoi("inspect test_bad_abi --json " + kTestPlugins);
  EXPECT_EQ(r.code, 1);
  const json j = json::parse(r.out);
  EXPECT_EQ(j["load_ok"], false);
  EXPECT_NE(j["load"].get<std::string>().find("was built for plugin ABI version 99 but this runtime has ABI version 2"),
            std::string::npos);
}

TEST(Cli, UsageErrorsExitTwoAsTheReadmeTableSays) {
  // CLI11 has its own code per kind of mistake (105-109); a shell expects 2 for all of them.
  EXPECT_EQ(Rsoi("run").code, 2) << "a required argument missing";
  EXPECT_EQ(Rsoi("frobnicate").code, 2) << "an unknown subcommand";
  EXPECT_EQ(Rsoi("run manifests/hello.json --frobnicate").code, 2) << "an unknown option";
  EXPECT_EQ(Rsoi("run manifests/hello.json --duration -1").code, 2) << "a value out of range";
  EXPECT_EQ(Rsoi("run manifests/hello.json --record-compression bzip2").code, 2) << "a value not among the choices";
  EXPECT_EQ(Rsoi("").code, 2) << "no subcommand";
  EXPECT_EQ(Rsoi("--help").code, 0);
  EXPECT_EQ(Rsoi("run --help").code, 0);
  EXPECT_EQ(Rsoi("--version").code, 0);
}

TEST(Cli, MissingFilesFailWithExitOne) {
  const std::string err = Temp("missing_err").string();
  EXPECT_EQ(Rsoi("validate manifests/nope.json", err).code, 1);
  EXPECT_EQ(Slurp(err), "manifests/nope.json: no such file\n");
}

TEST(Cli, ABareManifestNameRunsTheExampleManifest) {
  const std::string err = Temp("by_name_err").string();
  const Result v = Rsoi("validate hello palpation", err);
  EXPECT_EQ(v.code, 0) << Slurp(err);
  EXPECT_EQ(v.out.substr(0, v.out.find('\n')), "manifests/hello.json: valid (4 instances, 2 connections)");
  EXPECT_NE(v.out.find("manifests/palpation.json: valid ("), std::string::npos) << v.out;
  const fs::path out = Temp("by_name");
  ASSERT_EQ(Rsoi("run hello -q --duration 0.1 --out " + out.string()).code, 0);
  EXPECT_TRUE(fs::exists(out / "signal.csv"));
}

TEST(Cli, AnUnknownManifestNameFailsNamingTheNearestExample) {
  // Every example manifest is found by name: in manifests/ here and in the build tree's share/rsoi.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator("manifests")) {
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "\"" : ", \"") + n + "\"";
  const fs::path share =
      (fs::path(RSOI_BINARY).parent_path() / ".." / "share" / "rsoi" / "manifests").lexically_normal();
  const std::string err = Temp("unknown_name_err").string();
  EXPECT_EQ(Rsoi("run palpaton -q", err).code, 1);
  EXPECT_EQ(Slurp(err),
            "palpaton: no such file, and no manifest of that name (did you mean \"palpation\"?); "
            "manifests by name: " +
                list + " (searched manifests, " + share.string() + ")\n");
}

}  // namespace
