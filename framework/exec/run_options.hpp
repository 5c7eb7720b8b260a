#pragma once
/// @file
/// What `rsoi run` asks of a deployment beyond its manifest, and the exit codes it answers with.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "record/recorder.hpp"

namespace rsoi::framework {

class ProgressLine;

/// `rsoi run --serve`: the live view (serve/live_view.hpp).
struct ServeOptions {
  std::string address = "127.0.0.1";  ///< loopback unless told
  std::uint16_t port = 8765;          ///< 0: any free port (tests)
  /// When set, required on the WebSocket, the API and the image streams (`?token=` or
  /// `Authorization: Bearer`).
  std::string token;
  double scalar_rate_hz = 50.0;  ///< at most this many samples/s of a non-image port
  std::size_t client_queue_frames = 512;
  std::size_t client_queue_bytes = 32u << 20;
};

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
  /// A split deployment: seconds to wait, once configured and active, for the other processes to
  /// be too before the clock starts (`rsoi run --wait-peers`; 0: start at once).
  double wait_peers_s = 60.0;
  /// `--security DIR`: secure the DDS participants with the files of `rsoi security init` in DIR
  /// (the manifest's `security` paths relative to it). Unset: secured only when the manifest has a
  /// `security` section.
  std::optional<std::string> security_dir;
  /// Record every output port that feeds a connection to this MCAP file (`rsoi run --record`).
  std::optional<RecordOptions> record;
  /// Serve the live view (`rsoi run --serve`).
  std::optional<ServeOptions> serve;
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
