#include "exec/deployment.hpp"

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "common/text.hpp"
#include "exec/progress.hpp"
#include "exec/wall_clock.hpp"
#include "graph/graph.hpp"
#include "security/security.hpp"

namespace rsoi::framework {

namespace fs = std::filesystem;

namespace {

/// Which processes the manifest names ("" for instances without one), and which one to run.
void CheckProcess(const Manifest& m, const RunOptions& options) {
  std::vector<std::string> names;
  for (const auto& inst : m.instances) {
    if (std::find(names.begin(), names.end(), inst.process) == names.end()) names.push_back(inst.process);
  }
  std::vector<std::string> shown;
  shown.reserve(names.size());
  for (const auto& n : names) shown.push_back(n.empty() ? "(default)" : n);
  if (options.process.empty()) {
    if (names.size() > 1) {
      std::vector<std::string> commands;
      for (const auto& n : names) {
        if (!n.empty()) commands.push_back("rsoi run " + m.file + " --process " + n);
      }
      const std::string hint = fmt::format("{}", fmt::join(commands, "; "));
      throw SetupError(Error(m.file, "",
                             "the deployment is split over " + std::to_string(names.size()) + " processes (" +
                                 QuotedList(shown) + "); start one rsoi per process: " + hint +
                                 (std::find(names.begin(), names.end(), "") != names.end()
                                      ? " (instances without \"process\" belong to none of them: give them one)"
                                      : "")));
    }
    return;
  }
  if (std::find(names.begin(), names.end(), options.process) == names.end()) {
    throw SetupError(Error(m.file, "",
                           "--process " + Quote(options.process) + " names no process of this manifest" +
                               DidYouMean(options.process, m.Processes()) + " (processes: " + QuotedList(shown) + ")"));
  }
  if (names.size() > 1 && m.clock == ClockKind::kSim) {
    throw SetupError(Error(m.file, "/clock",
                           "a deployment split over processes needs \"clock\": \"real\" (each process "
                           "would run its own virtual time as fast as it can); got \"sim\""));
  }
}

}  // namespace

Deployment::Deployment(ValidatedDeployment validated, RunOptions options)
    : v_(std::move(validated)), options_(std::move(options)) {
  const Manifest& m = v_.manifest;
  output_dir_ = !options_.output_dir.empty() ? options_.output_dir
                : !m.output_dir.empty()      ? m.output_dir
                                             : (fs::path("out") / m.name).string();
  // Processes of one deployment on one host must not overwrite each other's artefacts (an explicit
  // --out is taken as given).
  if (options_.output_dir.empty() && !options_.process.empty() && m.Processes().size() > 1)
    output_dir_ = (fs::path(output_dir_) / options_.process).string();
  const std::optional<double> duration = options_.duration_s ? options_.duration_s : m.duration_s;
  end_ns_ = duration ? FromSeconds(*duration) : 0;
  data_dirs_ = DataSearchPath(m.path.parent_path());
}

Deployment::~Deployment() {
  if (live_) live_->Stop();  // it reads the instances
  // Components first (an any-type input frees its sample through its channel's type), then what
  // their ports were bound to, then (with local_) the libraries.
  local_.DestroyComponents();
  modes_.reset();
  live_.reset();
  recording_.recorder.reset();
  executor_.reset();
  peers_.reset();  // its writer and reader are the wiring's transport's (its publisher thread)
  wiring_.reset();
}

std::unique_ptr<Deployment> Deployment::Create(ValidatedDeployment validated, RunOptions options) {
  CheckProcess(validated.manifest, options);
  std::unique_ptr<Deployment> d(new Deployment(std::move(validated), std::move(options)));
  const Manifest& m = d->v_.manifest;
  const std::string& process = d->options_.process;
  d->local_ = LocalInstances::Load(d->v_, process);
  d->modes_ = std::make_unique<ModeCoordinator>(d->v_, d->local_, process);
  NetworkOptions network{d->options_.domain_id, d->options_.partition, std::nullopt};
  const bool dds = !m.ros2.empty() || std::any_of(m.connections.begin(), m.connections.end(),
                                                  [](const auto& c) { return c.transport == Transport::kDds; });
  if ((m.security.present || d->options_.security_dir) && dds)
    network.security =
        security::Resolve(m, process, d->options_.security_dir.value_or(""), network.domain_id.value_or(m.domain_id),
                          network.partition.value_or(m.partition));
  d->wiring_ = std::make_unique<Wiring>(d->v_, d->local_, d->modes_->ports(), process, network);
  Deployment* self = d.get();
  d->recording_ = StartRecording(d->v_, d->local_, d->options_, d->output_dir_, [self](const std::string& what) {
    self->CriticalStop("the recording " + self->recording_.path + " failed: " + what);
  });
  d->executor_ = std::make_unique<Executor>(d->v_, d->local_, *d->wiring_, self);
  std::unique_ptr<ModeBus> bus;
  if (d->wiring_->transport() && m.modes.present && !process.empty() && m.Processes().size() > 1)
    bus = d->wiring_->transport()->CreateModeBus();
  d->modes_->Attach(std::move(bus), d->executor_->Order(), self);
  // Made before the instances configure, so that discovery of its topic overlaps their set-up.
  if (d->wiring_->transport() && !process.empty() && m.Processes().size() > 1)
    d->peers_ = std::make_unique<PeerBarrier>(*d->wiring_->transport(), m.Processes(), process);
  for (const auto& inst : d->local_.list()) {
    inst->set_fault_handler([self](Instance& failed) {
      if (failed.critical())
        self->CriticalStop("critical instance '" + failed.id() + "' failed: " + failed.stats().last_error);
    });
  }
  if (d->options_.serve) d->StartLiveView();
  return d;
}

void Deployment::StartLiveView() {
  const Manifest& m = v_.manifest;
  const ServeOptions& serve = *options_.serve;
  LiveSources sources;
  sources.validated = &v_;
  sources.local = &local_;
  sources.modes = modes_.get();
  sources.wiring = wiring_.get();
  sources.now = &live_now_;
  sources.process = options_.process;
  // The graph as `rsoi graph --svg` draws it, kept beside the run's other artefacts.
  std::error_code ec;
  fs::create_directories(output_dir_, ec);
  const fs::path dot = fs::path(output_dir_) / "graph.dot";
  const fs::path svg = fs::path(output_dir_) / "graph.svg";
  std::ofstream(dot) << ToDot(v_);
  const std::string cmd = "dot -Tsvg '" + dot.string() + "' -o '" + svg.string() + "' 2>/dev/null";
  if (std::system(cmd.c_str()) == 0) {
    std::ostringstream text;
    text << std::ifstream(svg).rdbuf();
    sources.graph_svg = text.str();
  } else {
    spdlog::warn("live view: Graphviz `dot` failed or is not installed: the page shows no graph");
  }
  try {
    live_ = std::make_unique<LiveView>(std::move(sources), serve);
    live_->Start();
  } catch (const std::exception& e) {
    live_.reset();
    throw SetupError(Error(m.file, "", std::string("--serve: ") + e.what()));
  }
  spdlog::info("live view: {} (Foxglove: ws://{}:{})", live_->url(), serve.address, live_->port());
  if (!IsLoopbackAddress(serve.address)) {
    if (serve.token.empty()) {
      spdlog::warn(
          "the live view listens on {} beyond loopback and is unauthenticated: anyone who reaches it can "
          "watch the deployment and switch its modes; give --serve-token",
          serve.address);
    } else {
      spdlog::info(
          "the live view listens on {} beyond loopback; the WebSocket, the API and the streams require "
          "the token",
          serve.address);
    }
  }
}

void Deployment::CriticalStop(std::string reason) {
  if (!stop_.critical.exchange(true)) outcome_.SetStopReason(std::move(reason));
}

void Deployment::Log(const std::string& instance_id, LogLevel level, std::string_view message) {
  switch (level) {
    case LogLevel::kDebug:
      spdlog::debug("[{}] {}", instance_id, message);
      break;
    case LogLevel::kInfo:
      spdlog::info("[{}] {}", instance_id, message);
      break;
    case LogLevel::kWarn:
      spdlog::warn("[{}] {}", instance_id, message);
      break;
    case LogLevel::kError:
      spdlog::error("[{}] {}", instance_id, message);
      break;
  }
}

bool Deployment::Start() {
  std::error_code ec;
  std::filesystem::create_directories(output_dir_, ec);
  if (ec) {
    spdlog::error("cannot create the output directory {}: {}", output_dir_, ec.message());
    return false;
  }
  const Manifest& m = v_.manifest;
  bool ok = true;
  for (const auto& inst : local_.list()) {
    const auto& decl = m.instances[inst->index()];
    const Config config = Config::Parse(decl.config.dump(), m.file, decl.Pointer() + "/config");
    if (!inst->Configure(config)) ok = false;  // the instance logged why
  }
  if (!ok) {
    outcome_.SetStopReason("configuration failed", true);
    spdlog::error("the deployment does not start: an instance failed to configure");
    return false;
  }
  if (!modes_->ActivateStartMode()) {
    outcome_.SetStopReason("activation failed", true);
    return false;
  }
  return true;
}

void Deployment::Progress(TimeNs now, bool force) {
  const std::int64_t wall = WallNs();
  if (!options_.progress) return;
  if (!force && wall - last_progress_wall_ns_ < 2 * kNsPerSecond) return;
  if (!force && wall - start_wall_ns_ < 2 * kNsPerSecond) return;
  last_progress_wall_ns_ = wall;
  // Speed and ETA from the first tick on: configuring and activating (files, renderers) is not
  // the pace of the rest.
  const std::string text = ProgressText(now, end_ns_, static_cast<double>(wall - loop_start_wall_ns_) * 1e-9);
  if (options_.progress_line != nullptr) {
    options_.progress_line->Show(text);
  } else {
    spdlog::info("{}", text);
  }
}

void Deployment::Shutdown(TimeNs now) {
  // On a critical stop every instance of this process goes to its safe state first (the other
  // processes' runtimes do the same for theirs when their inputs go stale or they stop).
  if (stop_.critical.load()) {
    for (const auto& inst : local_.list()) inst->SafeState();
  }
  const std::vector<Instance*> order = executor_->Order();
  for (auto it = order.rbegin(); it != order.rend(); ++it) (*it)->Finalize(now);
}

ExitCode Deployment::Run() {
  start_wall_ns_ = WallNs();
  last_progress_wall_ns_ = start_wall_ns_;
  if (!Start()) {
    Shutdown(0);
    outcome_.exit_code = ExitCode::kSetup;
  } else {
    if (peers_) {
      (void)peers_->Wait(
          options_.wait_peers_s, [this] { return stop_.Stopping(); }, [this] { return wiring_->RemoteEndsMatched(); });
    }
    loop_start_wall_ns_ = WallNs();
    const Manifest& m = v_.manifest;
    // ROS time of the real clock: the epoch at the run's start.
    if (m.clock == ClockKind::kReal && wiring_->ros2() != nullptr) {
      wiring_->ros2()->SetTimeOffset(
          std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
              .count());
    }
    Executor::Hooks hooks;
    hooks.before_tick = [this](TimeNs now) {
      live_now_.store(now, std::memory_order_relaxed);
      modes_->BeforeTick(now);
    };
    hooks.progress = [this](TimeNs now) { Progress(now, false); };
    outcome_.ran_ns = executor_->Run(m.clock, end_ns_, stop_, hooks);
    // A line redrawn in place ends showing where the run stopped, not its last report.
    if (options_.progress_line != nullptr && options_.progress_line->shown()) {
      if (end_ns_ == 0 || outcome_.ran_ns >= end_ns_) {
        options_.progress_line->Show(
            ProgressText(outcome_.ran_ns, end_ns_, static_cast<double>(WallNs() - loop_start_wall_ns_) * 1e-9));
      }
      options_.progress_line->Finish();
    }
    Shutdown(outcome_.ran_ns);
    if (stop_.critical.load()) {
      outcome_.exit_code = ExitCode::kCriticalFault;
    } else if (stop_.requested) {
      switch (stop_signal_number_.load()) {
        case SIGINT:
          outcome_.exit_code = ExitCode::kInterrupted;
          outcome_.SetStopReason("interrupted (SIGINT)", true);
          break;
        case SIGTERM:
          outcome_.exit_code = ExitCode::kTerminated;
          outcome_.SetStopReason("terminated (SIGTERM)", true);
          break;
        default:
          outcome_.SetStopReason("stopped on request", true);
      }
    }
  }
  if (live_) live_->Stop();
  wiring_->FlushRemoteWriters(1'000'000'000);  // the last ticks' samples are written before they are counted
  outcome_.wall_s = static_cast<double>(WallNs() - start_wall_ns_) * 1e-9;
  if (recording_.recorder) {
    recording_.recorder->Finish(Summary());
    // A critical recording that failed while the last samples were written fails the run too.
    if (recording_.critical && !recording_.recorder->error().empty() && outcome_.exit_code == ExitCode::kOk) {
      outcome_.exit_code = ExitCode::kCriticalFault;
      outcome_.SetStopReason("the recording " + recording_.path + " failed: " + recording_.recorder->error(), true);
    }
  }
  if (options_.write_summary) (void)WriteSummary(Summary(), output_dir_);
  return outcome_.exit_code;
}

nlohmann::json Deployment::Summary() const {
  const Manifest& m = v_.manifest;
  nlohmann::json j;
  j["manifest"] = m.file;
  j["name"] = m.name;
  j["clock"] = m.clock == ClockKind::kSim ? "sim" : "real";
  j["seed"] = m.seed;
  j["runtime_s"] = ToSeconds(outcome_.ran_ns);
  j["wall_s"] = outcome_.wall_s;
  j["exit_code"] = static_cast<int>(outcome_.exit_code);
  j["stop_reason"] = outcome_.StopReason();
  j["output_dir"] = output_dir_;
  if (recording_.recorder) j["recording"] = recording_.recorder->Summary();
  if (live_) j["serve"] = live_->Summary();
  if (m.clock == ClockKind::kReal)
    j["realtime_scheduling"] = {{"enabled", executor_->realtime_scheduling()}, {"note", executor_->realtime_note()}};
  if (m.modes.present) {
    j["mode"] = modes_->mode();
    j["mode_changes"] = modes_->ChangesSummary();
  }
  j["rate_groups"] = executor_->Summary(m.clock);
  if (!options_.process.empty()) j["process"] = options_.process;
  if (peers_) j["peers"] = peers_->Summary();
  if (wiring_->transport()) {
    j["dds"] = {{"domain_id", wiring_->domain_id()}, {"partition", wiring_->partition()}};
    if (!wiring_->identity().empty()) j["dds"]["security"] = {{"identity", wiring_->identity()}};
  }
  j["instances"] = InstancesSummary(v_, local_);
  j["connections"] = wiring_->ConnectionsSummary();
  if (Ros2Transport* ros2 = wiring_->ros2()) {
    j["ros2"] = {{"domain_id", wiring_->ros2_domain()}, {"endpoints", wiring_->Ros2Summary()}};
    if (m.clock == ClockKind::kSim) j["ros2"]["clock_published"] = ros2->clock_published();
  }
  return j;
}

}  // namespace rsoi::framework
