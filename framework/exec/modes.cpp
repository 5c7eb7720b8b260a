#include "exec/modes.hpp"

#include <algorithm>
#include <chrono>
#include <functional>

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "common/text.hpp"
#include "exec/wall_clock.hpp"

namespace rsoi::framework {

using rsoi::detail::ComponentAccess;

ModeCoordinator::ModeCoordinator(const ValidatedDeployment& v, const LocalInstances& local, std::string process)
    : v_(v), local_(local), process_(std::move(process)), processes_(v.manifest.Processes()) {}

void ModeCoordinator::Attach(std::unique_ptr<ModeBus> bus, std::vector<Instance*> order,
                             rsoi::detail::RuntimeServices* services) {
  bus_ = std::move(bus);
  order_ = std::move(order);
  ComponentAccess::Setup(ports_, std::string(kRuntimeInstanceId), services, &now_, 0, 0);
}

bool ModeCoordinator::InMode(std::size_t i, const std::string& mode) const {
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

bool ModeCoordinator::ActivateStartMode() {
  mode_ = v_.start_mode;
  const auto& sets = v_.manifest.modes.sets;
  if (const auto it = sets.find(mode_); it != sets.end()) live_mode_.store(&it->first, std::memory_order_release);
  bool ok = true;
  for (Instance* inst : order_) {
    if (InMode(inst->index(), mode_) && !inst->Activate(0)) {
      spdlog::error("instance '{}' ({}) did not activate", inst->id(), inst->plugin_name());
      ok = false;
    }
  }
  return ok;
}

void ModeCoordinator::BeforeTick(TimeNs now) {
  now_ = now;
  const auto& schedule = v_.manifest.modes.schedule;
  while (next_schedule_ < schedule.size() && FromSeconds(schedule[next_schedule_].at_s) <= now) {
    ChangeTo(schedule[next_schedule_].mode, 0, now);
    ++next_schedule_;
  }
  if (ports_.mode_command.connected() && ports_.mode_command.Read() == ReadStatus::kNew)
    Handle(ports_.mode_command.value(), now);
  {
    std::unique_lock<std::mutex> lock(inbox_mutex_, std::try_to_lock);
    if (lock.owns_lock() && !inbox_.empty()) taken_.swap(inbox_);
  }
  for (const auto& cmd : taken_) Handle(cmd, now);
  taken_.clear();
  if (bus_ != nullptr) Exchange(now);
}

std::uint64_t ModeCoordinator::Submit(const std::string& mode) {
  msg::ModeCommand cmd;
  cmd.mode = mode;
  // Ids of their own, from 10^12 up, so they are not mistaken for a connected sender's (and stay
  // exact as a JavaScript number).
  cmd.request_id = kExternalRequestIds + submitted_.fetch_add(1, std::memory_order_relaxed) + 1;
  std::lock_guard<std::mutex> lock(inbox_mutex_);
  inbox_.push_back(std::move(cmd));
  return inbox_.back().request_id;
}

void ModeCoordinator::Handle(const msg::ModeCommand& cmd, TimeNs now) {
  if (bus_ == nullptr) {
    ChangeTo(cmd.mode, cmd.request_id, now);
    return;
  }
  Pending p;
  p.command = cmd;
  p.command.header.frame_id = process_;
  p.command.header.seq = (std::hash<std::string>{}(process_) << 20) ^ ++requests_;
  p.give_up_wall_ns = WallNs() + 2 * kNsPerSecond;
  bus_->Request(p.command);
  pending_.push_back(std::move(p));
}

void ModeCoordinator::Exchange(TimeNs now) {
  msg::ModeCommand request;
  while (bus_->TakeRequest(request)) {
    msg::ModeAck ack = Apply(request.mode, request.request_id, now);
    ack.header.frame_id = process_;
    ack.header.seq = request.header.seq;
    bus_->Report(ack);
  }
  msg::ModeAck report;
  while (bus_->TakeReport(report)) {
    for (auto& p : pending_) {
      if (p.command.header.seq == report.header.seq) p.reports[report.header.frame_id] = report;
    }
  }
  const std::int64_t wall = WallNs();
  for (auto it = pending_.begin(); it != pending_.end();) {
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
    ack.header.seq = ++acks_;
    ack.request_id = it->command.request_id;
    ack.mode = it->command.mode;
    ack.success = missing.empty();
    const auto own = it->reports.find(process_);
    ack.previous_mode = own != it->reports.end() ? own->second.previous_mode : mode_;
    std::vector<std::string> messages;
    for (const auto& [proc, r] : it->reports) {
      ack.success = ack.success && r.success;
      ack.activated.insert(ack.activated.end(), r.activated.begin(), r.activated.end());
      ack.deactivated.insert(ack.deactivated.end(), r.deactivated.begin(), r.deactivated.end());
      if (!r.message.empty()) messages.push_back(proc + ": " + r.message);
    }
    if (!missing.empty()) {
      messages.push_back("no report from process(es) " + QuotedList(missing) + " within 2 s");
      spdlog::warn("mode change to '{}': no report from {}", ack.mode, QuotedList(missing));
    }
    ack.message = fmt::format("{}", fmt::join(messages, "; "));
    ports_.mode_ack.Write(ack);
    it = pending_.erase(it);
  }
}

void ModeCoordinator::ChangeTo(const std::string& mode, std::uint64_t request_id, TimeNs now) {
  ports_.mode_ack.Write(Apply(mode, request_id, now));
}

msg::ModeAck ModeCoordinator::Apply(const std::string& mode, std::uint64_t request_id, TimeNs now) {
  now_ = now;
  msg::ModeAck ack;
  ack.header.stamp_ns = now;
  ack.header.seq = changes_.size() + 1;
  ack.request_id = request_id;
  ack.mode = mode;
  ack.previous_mode = mode_;
  if (!v_.manifest.modes.present || v_.manifest.modes.sets.count(mode) == 0) {
    ack.success = false;
    ack.message = "unknown mode \"" + mode + "\"";
    spdlog::warn("mode change to '{}' refused: unknown mode", mode);
  } else {
    ack.success = true;
    std::vector<std::string> failures;
    // Deactivate in reverse manifest order, then activate in execution order.
    const auto& list = local_.list();
    for (auto it = list.rbegin(); it != list.rend(); ++it) {
      Instance& inst = **it;
      if (InMode(inst.index(), mode_) && !InMode(inst.index(), mode) && inst.Deactivate(now)) {
        ack.deactivated.push_back(inst.id());
      }
    }
    for (Instance* inst : order_) {
      if (!InMode(inst->index(), mode) || inst->state() == LifecycleState::kActive) continue;
      if (inst->Activate(now)) {
        ack.activated.push_back(inst->id());
      } else {
        ack.success = false;
        failures.push_back("'" + inst->id() + "' did not activate (" + std::string(ToString(inst->state())) + ")");
      }
    }
    ack.message = fmt::format("{}", fmt::join(failures, "; "));
    mode_ = mode;
    live_mode_.store(&v_.manifest.modes.sets.find(mode)->first, std::memory_order_release);
    spdlog::info("mode {} -> {} at t={:.3f} s: {} activated, {} deactivated{}", ack.previous_mode, mode, ToSeconds(now),
                 ack.activated.size(), ack.deactivated.size(), ack.success ? "" : "; " + ack.message);
  }
  changes_.push_back({now, ack});
  return ack;
}

nlohmann::json ModeCoordinator::ChangesSummary() const {
  nlohmann::json changes = nlohmann::json::array();
  for (const auto& r : changes_) {
    changes.push_back({{"at_s", ToSeconds(r.at)},
                       {"from", r.ack.previous_mode},
                       {"to", r.ack.mode},
                       {"request_id", r.ack.request_id},
                       {"success", r.ack.success},
                       {"message", r.ack.message},
                       {"activated", r.ack.activated},
                       {"deactivated", r.ack.deactivated}});
  }
  return changes;
}

}  // namespace rsoi::framework
