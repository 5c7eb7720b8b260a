// rsoi: validate, run, inspect and draw RSOI deployments.
#include <unistd.h>

#include <iostream>
#include <memory>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "cli/commands.hpp"
#include "exec/progress.hpp"
#include "exec/run_options.hpp"
#include "rsoi/abi.hpp"

int main(int argc, char** argv) {
  using namespace rsoi::framework::cli;
  CLI::App app{"RSOI — Robotic Surgery Open Interface runtime"};
  app.set_version_flag("--version", std::string("rsoi ") + RSOI_SDK_VERSION_STRING + " (plugin ABI " +
                                        std::to_string(RSOI_SDK_ABI_VERSION) + ")");
  app.require_subcommand(1);
  CommonOptions common;
  std::vector<std::string> plugin_path;
  bool no_default_path = false;
  auto add_common = [&](CLI::App* sub) {
    sub->add_option("--plugin-path", plugin_path, "Extra directory searched for plugin.json files (repeatable)")
        ->allow_extra_args(false);
    sub->add_flag("--json", common.json, "Machine-readable JSON output on stdout");
    sub->add_flag("--no-default-plugin-path", no_default_path,
                  "Search only --plugin-path and the manifest's plugin_path (not RSOI_PLUGIN_PATH or the install)");
  };

  RunArgs run;
  auto* run_cmd = app.add_subcommand("run", "Validate, then run a deployment manifest");
  run_cmd->add_option("manifest", run.manifest, "Deployment manifest (JSON)")->required();
  run_cmd->add_option("--out", run.out_dir, "Directory for artefacts and summary.json");
  run_cmd->add_option("--duration", run.duration_s, "Run time in seconds (overrides the manifest)")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--mode", run.mode, "Start in this mode");
  run_cmd->add_option("--process", run.process,
                      "Run only the instances of this process (one rsoi per process of a split manifest)");
  run_cmd->add_option("--domain-id", run.domain_id, "DDS domain (overrides the manifest's domain_id)")
      ->check(CLI::Range(0, 232));
  run_cmd->add_option("--partition", run.partition, "DDS partition (overrides the manifest's partition)");
  run_cmd
      ->add_option("--wait-peers", run.wait_peers_s,
                   "A split deployment: seconds to wait, configured and active, for the other processes before "
                   "the clock starts (default 60; 0: start at once)")
      ->check(CLI::NonNegativeNumber);
  run_cmd->add_option("--security", run.security,
                      "Secure the DDS participants (DDS Security) with the files `rsoi security init` wrote here");
  run_cmd->add_option(
      "--record", run.record,
      "Record every connection's stream to this MCAP file (ROS 2 types; Foxglove and ros2 bag open it)");
  run_cmd
      ->add_option("--record-compression", run.record_compression,
                   "Chunk compression of the recording (default: the manifest's record section, else zstd)")
      ->check(CLI::IsMember({"none", "lz4", "zstd"}));
  run_cmd
      ->add_option("--record-chunk-kib", run.record_chunk_kib,
                   "Uncompressed size of a recording chunk in KiB (default: the manifest's, else 4096)")
      ->check(CLI::Range(1, 1 << 20));
  run_cmd->add_flag("--record-critical", run.record_critical,
                    "Stop the deployment (as a critical fault) when the recording cannot be written");
  run_cmd
      ->add_option("--serve", run.serve,
                   "Serve the live view (a page, and the Foxglove WebSocket) on [ADDR:]PORT (default 127.0.0.1:8765; "
                   "an address beyond loopback must be given)")
      ->expected(0, 1);
  run_cmd->add_option("--serve-token", run.serve_token,
                      "Require this token on the live view's WebSocket, API and streams (?token=...)");
  run_cmd
      ->add_option("--serve-rate", run.serve_rate_hz,
                   "At most this many samples/s of each non-image port to live-view clients (default 50)")
      ->check(CLI::Range(0.1, 10000.0));
  run_cmd->add_flag("--quiet,-q", run.quiet, "No progress and no summary table");
  add_common(run_cmd);

  // rsoi replay FILE.mcap MANIFEST: run MANIFEST with every mcap_player playing FILE.
  RunArgs replay;
  std::string replay_file;
  auto* replay_cmd = app.add_subcommand("replay", "Run a manifest whose mcap_player instances play this recording");
  replay_cmd->add_option("file", replay_file, "MCAP recording")->required()->check(CLI::ExistingFile);
  replay_cmd->add_option("manifest", replay.manifest, "Deployment manifest with mcap_player instances")->required();
  replay_cmd->add_option("--out", replay.out_dir, "Directory for artefacts and summary.json");
  replay_cmd->add_option("--duration", replay.duration_s, "Run time in seconds (overrides the manifest)")
      ->check(CLI::PositiveNumber);
  replay_cmd->add_option("--record", replay.record, "Record the replayed run too, to this MCAP file");
  replay_cmd->add_flag("--quiet,-q", replay.quiet, "No progress and no summary table");
  add_common(replay_cmd);

  std::string bag_file;
  auto* bag_cmd = app.add_subcommand("bag", "Look into recordings (MCAP)");
  bag_cmd->require_subcommand(1);
  auto* bag_info_cmd = bag_cmd->add_subcommand("info", "Channels, types, counts and duration of a recording");
  bag_info_cmd->add_option("file", bag_file, "MCAP file")->required()->check(CLI::ExistingFile);
  add_common(bag_info_cmd);
  std::string echo_file, echo_topic;
  std::uint64_t echo_limit = 0;
  auto* bag_echo_cmd =
      bag_cmd->add_subcommand("echo", "A topic's messages as JSON lines (decoded by the ROS 2 mapping)");
  bag_echo_cmd->add_option("file", echo_file, "MCAP file")->required()->check(CLI::ExistingFile);
  bag_echo_cmd->add_option("topic", echo_topic, "Topic, e.g. /slave/measured_cp")->required();
  bag_echo_cmd->add_option("--limit,-n", echo_limit, "Print at most this many messages (0: all)");

  TopicArgs topic;
  auto* topic_cmd = app.add_subcommand("topic", "Live DDS topics, RSOI's and ROS 2's (as ros2 topic shows them)");
  topic_cmd->require_subcommand(1);
  auto topic_common = [&](CLI::App* c) {
    c->add_option("--domain-id", topic.domain_id, "DDS domain (default: ROS_DOMAIN_ID, else 0)")
        ->check(CLI::Range(0, 232));
    c->add_option("--wait", topic.wait_s, "Seconds of discovery before answering (default 1)")
        ->check(CLI::PositiveNumber);
    auto* security = c->add_option(
        "--security", topic.security,
        "Join a secured deployment (DDS Security) with an identity of this directory (rsoi security init)");
    c->add_option("--process", topic.process,
                  "With --security: the identity DIR/PROCESS/, a process's as rsoi run --process uses it (default: "
                  "the only one in DIR)")
        ->needs(security);
  };
  auto* topic_list_cmd = topic_cmd->add_subcommand("list", "Topics with their types (demangled) and endpoint counts");
  topic_list_cmd->add_flag("--json", topic.json, "As JSON");
  topic_common(topic_list_cmd);
  auto* topic_echo_cmd = topic_cmd->add_subcommand("echo", "A topic's messages as JSON lines, from its description");
  topic_echo_cmd->add_option("topic", topic.topic, "ROS name (/PSM1/measured_cp) or DDS topic")->required();
  topic_echo_cmd->add_option("--limit,-n", topic.limit, "Stop after this many messages (0: never)");
  topic_echo_cmd->add_option("--timeout", topic.timeout_s, "Stop after this many seconds without one (default 10)")
      ->check(CLI::PositiveNumber);
  topic_common(topic_echo_cmd);
  auto* topic_hz_cmd = topic_cmd->add_subcommand("hz", "A topic's rate, every second (as ros2 topic hz prints it)");
  topic_hz_cmd->add_option("topic", topic.topic, "ROS name or DDS topic")->required();
  topic_hz_cmd->add_option("--window,-w", topic.window, "Inter-arrival times averaged (default 10000)")
      ->check(CLI::PositiveNumber);
  topic_hz_cmd->add_option("--duration", topic.duration_s, "Stop after this many seconds (default: never)")
      ->check(CLI::PositiveNumber);
  topic_hz_cmd->add_option("--limit,-n", topic.limit, "Stop after this many reports (0: never)");
  topic_common(topic_hz_cmd);

  std::vector<std::string> to_validate;
  auto* val_cmd = app.add_subcommand("validate", "Check manifests (syntax, schema, graph) without running them");
  val_cmd->add_option("manifests", to_validate, "Deployment manifests")->required();
  add_common(val_cmd);

  auto* plugins_cmd = app.add_subcommand("plugins", "List the plugins found, with their ports");
  add_common(plugins_cmd);

  std::string plugin;
  bool no_load = false;
  auto* inspect_cmd = app.add_subcommand("inspect", "Show one plugin: ports, config, trigger; load-check it");
  inspect_cmd->add_option("plugin", plugin, "Plugin name")->required();
  inspect_cmd->add_flag("--no-load", no_load, "Do not load the library");
  add_common(inspect_cmd);

  std::string graph_manifest;
  std::string svg;
  auto* graph_cmd = app.add_subcommand("graph", "Print the deployment graph as Graphviz DOT");
  graph_cmd->add_option("manifest", graph_manifest, "Deployment manifest")->required();
  graph_cmd->add_option("--svg", svg, "Write SVG to this file with Graphviz instead of printing DOT");
  add_common(graph_cmd);

  SecurityArgs sec;
  std::string sign_dir;
  auto* sec_cmd =
      app.add_subcommand("security", "DDS Security: a CA, identities and signed permissions for a manifest");
  sec_cmd->require_subcommand(1);
  auto sec_common = [&](CLI::App* c) {
    c->add_option("manifest", sec.manifest, "Deployment manifest")->required();
    c->add_option("--out", sec.out, "The security directory")->required();
    c->add_option("--domain-id", sec.domain_id, "DDS domain granted (default: the manifest's domain_id)")
        ->check(CLI::Range(0, 232));
    c->add_option("--partition", sec.partition, "DDS partition granted (default: the manifest's partition)");
    c->add_option("--days", sec.days, "Validity of the identity certificates in days (default 3650)")
        ->check(CLI::PositiveNumber);
    c->add_option("--backdate", sec.backdate_days, "Start their validity this many days ago (default 0)")
        ->check(CLI::NonNegativeNumber);
    add_common(c);
  };
  auto* sec_init_cmd = sec_cmd->add_subcommand(
      "init", "A CA, a certificate and key per process, the signed governance and per-process permissions");
  sec_common(sec_init_cmd);
  auto* sec_issue_cmd = sec_cmd->add_subcommand(
      "issue", "A new certificate, key and signed permissions for one process (the CA in --out)");
  sec_common(sec_issue_cmd);
  sec_issue_cmd->add_option("--process", sec.process, "The process")->required();
  auto* sec_sign_cmd =
      sec_cmd->add_subcommand("sign", "Re-sign governance.xml and PROCESS/permissions.xml after editing them");
  sec_sign_cmd->add_option("dir", sign_dir, "The security directory")->required()->check(CLI::ExistingDirectory);

  std::vector<std::string> conformance_targets;
  int conformance_steps = 200;
  auto* conf_cmd = app.add_subcommand("conformance", "Run the plugin conformance suite on plugins");
  conf_cmd->add_option("plugins", conformance_targets, "Plugin names, plugin.json files or plugin libraries")
      ->required();
  conf_cmd->add_option("--steps", conformance_steps, "Steps per phase of the lifecycle walk")
      ->check(CLI::PositiveNumber);
  add_common(conf_cmd);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here too (exit code 0); a wrong command line exits 2, as shells'
    // own tools do, whatever CLI11's code for the particular mistake.
    const int code = app.exit(e);
    return code == 0 ? 0 : static_cast<int>(rsoi::framework::ExitCode::kUsage);
  }
  for (const auto& p : plugin_path) common.plugin_path.emplace_back(p);
  common.default_plugin_path = !no_default_path;
  // On a terminal `rsoi run` redraws its progress in place; log messages go above that line.
  std::unique_ptr<rsoi::framework::ProgressLine> progress_line;
  auto stderr_sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  spdlog::sink_ptr sink = stderr_sink;
  if (*run_cmd && !run.quiet && !common.json && rsoi::framework::ShouldRedrawInPlace(STDERR_FILENO)) {
    progress_line = std::make_unique<rsoi::framework::ProgressLine>(std::cerr);
    sink = std::make_shared<rsoi::framework::ProgressAwareSink>(stderr_sink, *progress_line);
    run.progress_line = progress_line.get();
  }
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("rsoi", sink));
  spdlog::set_pattern("[%^%l%$] %v");
  if (common.json || run.quiet || replay.quiet) spdlog::set_level(spdlog::level::warn);

  if (*run_cmd) return Run(run, common, std::cout, std::cerr);
  if (*replay_cmd) {
    replay.replay = replay_file;
    return Run(replay, common, std::cout, std::cerr);
  }
  if (*val_cmd) return Validate(to_validate, common, std::cout, std::cerr);
  if (*plugins_cmd) return Plugins(common, std::cout, std::cerr);
  if (*inspect_cmd) return Inspect(plugin, !no_load, common, std::cout, std::cerr);
  if (*conf_cmd) return Conformance(conformance_targets, conformance_steps, common, std::cout, std::cerr);
  if (*sec_init_cmd) return SecurityInit(sec, common, std::cout, std::cerr);
  if (*sec_issue_cmd) return SecurityIssue(sec, common, std::cout, std::cerr);
  if (*sec_sign_cmd) return SecuritySign(sign_dir, std::cout, std::cerr);
  if (*graph_cmd) return Graph(graph_manifest, svg, common, std::cout, std::cerr);
  if (*bag_info_cmd) return BagInfo(bag_file, common, std::cout, std::cerr);
  if (*bag_echo_cmd) return BagEcho(echo_file, echo_topic, echo_limit, std::cout, std::cerr);
  if (*topic_list_cmd) return TopicList(topic, std::cout, std::cerr);
  if (*topic_echo_cmd) return TopicEcho(topic, std::cout, std::cerr);
  if (*topic_hz_cmd) return TopicHz(topic, std::cout, std::cerr);
  return 2;
}
