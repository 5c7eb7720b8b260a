#pragma once
/// @file
/// The run report: how a run ended, and the summary printed at its end and written to
/// <output_dir>/summary.json.

#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

#include "exec/histogram.hpp"
#include "exec/local_instances.hpp"
#include "exec/run_options.hpp"

namespace rsoi::framework {

/// How the run ended. The stop reason may be set from any thread (a group's critical fault, the
/// recorder's): through SetStopReason, first one wins; read it through StopReason.
struct RunOutcome {
  ExitCode exit_code = ExitCode::kOk;
  double wall_s = 0;
  TimeNs ran_ns = 0;
  mutable std::mutex mutex;
  /// Sets the reason unless one was set before (or `overwrite`); true when this call set it.
  bool SetStopReason(std::string reason, bool overwrite = false) {
    std::lock_guard<std::mutex> guard(mutex);
    if (reason_set_ && !overwrite) return false;
    reason_set_ = true;
    stop_reason_ = std::move(reason);
    return true;
  }
  std::string StopReason() const {
    std::lock_guard<std::mutex> guard(mutex);
    return stop_reason_;
  }

 private:
  std::string stop_reason_ = "completed";
  bool reason_set_ = false;
};

/// {"count", "p50", "p99", "p999", "max", "mean"} of a latency histogram, in ns.
nlohmann::json LatencySummary(const LatencyHistogram& h);
/// The report's "instances": state, trigger, steps, achieved rate, step times, misses, errors and
/// safe states of every local instance, in manifest order.
/// `live`: while the run goes on, from another thread (the live view): without `last_error`, and
/// the rate over the time since the first activation as seen so far.
nlohmann::json InstancesSummary(const ValidatedDeployment& v, const LocalInstances& local, bool live = false);
/// The summary as the table `rsoi run` prints.
std::string SummaryText(const nlohmann::json& summary);
/// Writes <output_dir>/summary.json; logs (and returns false) when it cannot.
bool WriteSummary(const nlohmann::json& summary, const std::string& output_dir);

}  // namespace rsoi::framework
