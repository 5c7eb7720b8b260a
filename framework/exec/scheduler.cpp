// Execution: start-up, the rate-group loop under the sim or real clock, modes, shutdown.
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <shared_mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "common/text.hpp"
#include "exec/deployment.hpp"
#include "exec/progress.hpp"
#include "exec/runtime_component.hpp"

namespace rsoi::framework {

namespace {
std::int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

bool Deployment::InMode(std::size_t i, const std::string& mode) const {
  const ModesDecl& modes = v_.manifest.modes;
  if (!modes.present) return true;
  const std::string& id = v_.manifest.instances[i].id;
  bool in_any = false;
  for (const auto& [name, members] : modes.sets) {
    const bool here = std::find(members.begin(), members.end(), id) != members.end();
    if (here && name == mode) return true;
    in_any = in_any || here;
  }
  return !in_any;  // instances named by no mode always run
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
  for (std::size_t i = 0; i < instances_.size(); ++i) {
    if (!Local(i)) continue;
    const auto& decl = m.instances[i];
    const Config config = Config::Parse(decl.config.dump(), m.file, decl.Pointer() + "/config");
    if (!instances_[i]->Configure(config)) ok = false;  // the instance logged why
  }
  if (!ok) {
    stop_reason_ = "configuration failed";
    spdlog::error("the deployment does not start: an instance failed to configure");
    return false;
  }
  mode_ = v_.start_mode;
  for (const auto& g : groups_) {
    for (const auto& member : g.members) {
      if (InMode(member.index, mode_) && !member.instance->Activate(0)) {
        spdlog::error("instance '{}' ({}) did not activate", member.instance->id(), member.instance->plugin_name());
        ok = false;
      }
    }
  }
  if (!ok) stop_reason_ = "activation failed";
  return ok;
}

void Deployment::RunTick(RateGroup& g, TimeNs now) {
  g.now = now;
  for (const Member& member : g.members) {
    if (!member.Triggered()) continue;
    member.instance->Step();
  }
  for (IntraChannel* ch : g.delayed) ch->Commit();
  ++g.ticks;
}

void Deployment::ApplyModeEvents(TimeNs now) {
  now_ = now;
  // A schedule is followed by every process on its own clock; nothing to coordinate.
  const auto& schedule = v_.manifest.modes.schedule;
  while (next_schedule_ < schedule.size() && FromSeconds(schedule[next_schedule_].at_s) <= now) {
    ChangeMode(schedule[next_schedule_].mode, 0, now);
    ++next_schedule_;
  }
  if (runtime_->mode_command.connected() && runtime_->mode_command.Read() == ReadStatus::kNew) {
    const auto& cmd = runtime_->mode_command.value();
    if (mode_bus_ == nullptr) {
      ChangeMode(cmd.mode, cmd.request_id, now);
    } else {
      // Every process (this one too) applies it when it hears it; acknowledged once all reported.
      PendingMode p;
      p.command = cmd;
      p.command.header.frame_id = options_.process;
      p.command.header.seq = (std::hash<std::string>{}(options_.process) << 20) ^ ++mode_requests_;
      p.give_up_wall_ns = WallNs() + 2 * kNsPerSecond;
      mode_bus_->Request(p.command);
      pending_modes_.push_back(std::move(p));
    }
  }
  if (mode_bus_ != nullptr) ExchangeModes(now);
}

void Deployment::ExchangeModes(TimeNs now) {
  msg::ModeCommand request;
  while (mode_bus_->TakeRequest(request)) {
    msg::ModeAck ack = ApplyMode(request.mode, request.request_id, now);
    ack.header.frame_id = options_.process;
    ack.header.seq = request.header.seq;
    mode_bus_->Report(ack);
  }
  msg::ModeAck report;
  while (mode_bus_->TakeReport(report)) {
    for (auto& p : pending_modes_) {
      if (p.command.header.seq == report.header.seq) p.reports[report.header.frame_id] = report;
    }
  }
  const std::int64_t wall = WallNs();
  for (auto it = pending_modes_.begin(); it != pending_modes_.end();) {
    std::vector<std::string> missing;
    for (const auto& proc : processes_) {
      if (it->reports.count(proc) == 0) missing.push_back(proc);
    }
    if (!missing.empty() && wall < it->give_up_wall_ns) {
      ++it;
      continue;
    }
    // The deployment's acknowledgement: every process's part, or who did not answer.
    msg::ModeAck ack;
    ack.header.stamp_ns = now;
    ack.header.seq = ++mode_acks_;
    ack.request_id = it->command.request_id;
    ack.mode = it->command.mode;
    ack.success = missing.empty();
    const auto own = it->reports.find(options_.process);
    ack.previous_mode = own != it->reports.end() ? own->second.previous_mode : mode_;
    for (const auto& [proc, r] : it->reports) {
      ack.success = ack.success && r.success;
      ack.activated.insert(ack.activated.end(), r.activated.begin(), r.activated.end());
      ack.deactivated.insert(ack.deactivated.end(), r.deactivated.begin(), r.deactivated.end());
      if (!r.message.empty()) ack.message += (ack.message.empty() ? "" : "; ") + proc + ": " + r.message;
    }
    if (!missing.empty()) {
      ack.message += (ack.message.empty() ? "" : "; ") + std::string("no report from process(es) ") +
                     QuotedList(missing) + " within 2 s";
      spdlog::warn("mode change to '{}': no report from {}", ack.mode, QuotedList(missing));
    }
    runtime_->mode_ack.Write(ack);
    it = pending_modes_.erase(it);
  }
}

void Deployment::ChangeMode(const std::string& mode, std::uint64_t request_id, TimeNs now) {
  msg::ModeAck ack = ApplyMode(mode, request_id, now);
  runtime_->mode_ack.Write(ack);
}

msg::ModeAck Deployment::ApplyMode(const std::string& mode, std::uint64_t request_id, TimeNs now) {
  now_ = now;
  msg::ModeAck ack;
  ack.header.stamp_ns = now;
  ack.header.seq = mode_changes_.size() + 1;
  ack.request_id = request_id;
  ack.mode = mode;
  ack.previous_mode = mode_;
  if (!v_.manifest.modes.present || v_.manifest.modes.sets.count(mode) == 0) {
    ack.success = false;
    ack.message = "unknown mode \"" + mode + "\"";
    spdlog::warn("mode change to '{}' refused: unknown mode", mode);
  } else {
    const std::size_t n = instances_.size();
    ack.success = true;
    for (std::size_t i = n; i-- > 0;) {
      if (Local(i) && InMode(i, mode_) && !InMode(i, mode) && instances_[i]->Deactivate(now)) {
        ack.deactivated.push_back(instances_[i]->id());
      }
    }
    for (const auto& g : groups_) {
      for (const auto& member : g.members) {
        if (!InMode(member.index, mode) || member.instance->state() == LifecycleState::kActive) continue;
        if (member.instance->Activate(now)) {
          ack.activated.push_back(member.instance->id());
        } else {
          ack.success = false;
          ack.message += (ack.message.empty() ? "" : "; ") + ("'" + member.instance->id() + "' did not activate (" +
                                                              std::string(ToString(member.instance->state())) + ")");
        }
      }
    }
    mode_ = mode;
    spdlog::info("mode {} -> {} at t={:.3f} s: {} activated, {} deactivated{}", ack.previous_mode, mode, ToSeconds(now),
                 ack.activated.size(), ack.deactivated.size(), ack.success ? "" : "; " + ack.message);
  }
  mode_changes_.push_back({now, ack});
  return ack;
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

void Deployment::CountMisses(RateGroup& g, TimeNs done) {
  // A tick that ends after the next release missed its deadline; releases already passed are
  // skipped (and counted) rather than run in a burst.
  auto miss = [&] {
    ++g.deadline_misses;
    for (auto& member : g.members) {
      if (member.instance->state() == LifecycleState::kActive) ++member.instance->stats().deadline_misses;
    }
  };
  while (done > g.Release() + g.period_ns) {
    miss();
    g.Advance();
  }
  if (done > g.Release()) miss();
}

void Deployment::RunLoop() {
  if (v_.manifest.clock == ClockKind::kReal) {
    RunReal();
  } else {
    RunSim();
  }
}

void Deployment::RunSim() {
  std::uint64_t iterations = 0;
  while (!groups_.empty()) {
    // The group whose next release is earliest; ties go to the faster group (lower index).
    RateGroup* g = &groups_[0];
    for (auto& other : groups_) {
      if (other.Release() < g->Release()) g = &other;
    }
    const TimeNs release = g->Release();
    if (end_ns_ > 0 && release >= end_ns_) break;
    if (stop_requested_.load(std::memory_order_relaxed) || critical_stop_.load()) break;
    ApplyModeEvents(release);
    RunTick(*g, release);
    g->Advance();
    ran_ns_ = std::max(ran_ns_, release + g->period_ns);
    if ((++iterations & 1023) == 0) Progress(release, false);
  }
  if (end_ns_ > 0 && !critical_stop_.load() && !stop_requested_) ran_ns_ = end_ns_;
}

void Deployment::RunReal() {
  // One thread per rate group, each sleeping to absolute deadlines, so a slow low-rate group
  // never delays the 1 kHz loop. Ticks hold a shared lock; mode changes (applied by the fastest
  // group's thread) take it exclusively, between ticks of every group.
  const bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  const std::int64_t t0 = WallNs();
  // ROS time of the real clock: the epoch at the run's start.
  if (ros2_) {
    ros2_->SetTimeOffset(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count());
  }
  std::vector<std::thread> threads;
  threads.reserve(groups_.size());
  for (std::size_t gi = 0; gi < groups_.size(); ++gi) {
    threads.emplace_back([this, gi, t0] { RunGroupReal(gi, t0); });
  }
  for (auto& t : threads) t.join();
  ran_ns_ = WallNs() - t0;
  if (locked) (void)munlockall();
  if (realtime_scheduling_) {
    realtime_note_ = "SCHED_FIFO priority 80 on " + std::to_string(groups_.size()) + " rate-group thread(s)" +
                     (locked ? ", memory locked" : ", memory not locked");
  }
}

void Deployment::RunGroupReal(std::size_t gi, std::int64_t t0) {
  RateGroup& g = groups_[gi];
  const bool leader = gi == 0;
  sched_param param{};
  param.sched_priority = 80;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  {
    std::lock_guard<std::mutex> guard(report_mutex_);
    if (rc != 0 && realtime_note_.empty()) {
      realtime_scheduling_ = false;
      realtime_note_ = std::string("real-time scheduling not permitted (") + std::strerror(rc) +
                       "); running with the default scheduler";
      spdlog::warn("{}", realtime_note_);
    }
  }
  std::uint64_t iterations = 0;
  while (true) {
    const TimeNs release = g.Release();
    if (end_ns_ > 0 && release >= end_ns_) break;
    if (stop_requested_.load(std::memory_order_relaxed) || critical_stop_.load()) break;
    std::this_thread::sleep_until(std::chrono::steady_clock::time_point(std::chrono::nanoseconds(t0 + release)));
    const TimeNs now = WallNs() - t0;
    g.wake_latency_ns.Record(now - release);
    if (leader) {
      std::unique_lock<std::shared_mutex> lock(mode_mutex_);
      ApplyModeEvents(now);
    }
    {
      std::shared_lock<std::shared_mutex> lock(mode_mutex_);
      RunTick(g, now);
    }
    g.Advance();
    CountMisses(g, WallNs() - t0);
    if (leader && (++iterations & 255) == 0) Progress(now, false);
  }
}

void Deployment::Shutdown(TimeNs now) {
  if (critical_stop_.load()) {
    // Every instance of this process; the holes are other processes' instances (their own
    // runtime puts them in their safe state when its inputs go stale or it stops).
    for (auto& inst : instances_) {
      if (inst) inst->SafeState();
    }
  }
  for (std::size_t gi = groups_.size(); gi-- > 0;) {
    auto& members = groups_[gi].members;
    for (auto it = members.rbegin(); it != members.rend(); ++it) it->instance->Finalize(now);
  }
}

ExitCode Deployment::Run() {
  start_wall_ns_ = WallNs();
  last_progress_wall_ns_ = start_wall_ns_;
  if (!Start()) {
    Shutdown(0);
    exit_code_ = ExitCode::kSetup;
  } else {
    loop_start_wall_ns_ = WallNs();
    RunLoop();
    // A line redrawn in place ends showing where the run stopped, not its last report.
    if (options_.progress_line != nullptr && options_.progress_line->shown()) {
      if (end_ns_ == 0 || ran_ns_ >= end_ns_) {
        options_.progress_line->Show(
            ProgressText(ran_ns_, end_ns_, static_cast<double>(WallNs() - loop_start_wall_ns_) * 1e-9));
      }
      options_.progress_line->Finish();
    }
    Shutdown(ran_ns_);
    if (critical_stop_.load()) {
      exit_code_ = ExitCode::kCriticalFault;
    } else if (stop_requested_) {
      stop_reason_ = "interrupted";
    }
  }
  wall_s_ = static_cast<double>(WallNs() - start_wall_ns_) * 1e-9;
  if (recorder_) {
    recorder_->Finish(Summary());
    // A critical recording that failed while the last samples were written fails the run too.
    if (record_critical_ && !recorder_->error().empty() && exit_code_ == ExitCode::kOk) {
      exit_code_ = ExitCode::kCriticalFault;
      stop_reason_ = "the recording " + record_path_ + " failed: " + recorder_->error();
    }
  }
  if (options_.write_summary) WriteSummary();
  return exit_code_;
}

}  // namespace rsoi::framework
