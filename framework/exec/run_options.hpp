#pragma once
/// @file
/// What `rsoi run` asks of a deployment beyond its manifest, and the exit codes it answers with.

#include <optional>
#include <string>

#include "record/recorder.hpp"

namespace rsoi::framework {

class ProgressLine;

struct RunOptions {
  std::string output_dir;            ///< "" -> manifest outputs.dir -> "out/<name>"
  std::optional<double> duration_s;  ///< overrides the manifest
  bool progress = true;              ///< print progress on stderr for long runs
  /// Where progress goes when set (a terminal: one line redrawn in place); else one log line per
  /// report. Not owned; outlives the run.
  ProgressLine* progress_line = nullptr;
  bool write_summary = true;  ///< write <output_dir>/summary.json
  /// Run only the instances of this process ("" : all; refused when the manifest names several).
  std::string process;
  std::optional<int> domain_id;          ///< overrides the manifest's domain_id
  std::optional<std::string> partition;  ///< overrides the manifest's partition
  /// Record every output port that feeds a connection to this MCAP file (`rsoi run --record`).
  std::optional<RecordOptions> record;
};

/// Exit codes of `rsoi` (the README's table). A run stopped by SIGINT or SIGTERM exits as a shell
/// reports a process killed by the signal (128 + its number), after the clean shutdown.
enum class ExitCode : int {
  kOk = 0,
  kSetup = 1,          ///< the manifest, a plugin or the set-up failed; nothing ran
  kUsage = 2,          ///< the command line is wrong
  kCriticalFault = 3,  ///< a critical instance (or a critical recording) failed; safe states applied
  kInterrupted = 130,  ///< SIGINT
  kTerminated = 143,   ///< SIGTERM
};

}  // namespace rsoi::framework
