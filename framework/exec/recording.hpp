#pragma once
/// @file
/// `rsoi run --record` and the manifest's `record` section: which output ports are tapped into
/// the MCAP recorder, and the recorder started.

#include <functional>
#include <memory>
#include <string>

#include "exec/local_instances.hpp"
#include "exec/run_options.hpp"
#include "record/recorder.hpp"

namespace rsoi::framework {

/// A started recording (recorder nullptr: nothing is recorded).
struct Recording {
  std::unique_ptr<Recorder> recorder;
  bool critical = false;  ///< its failure stops the run (exit 3)
  std::string path;
};

/// Taps every output port the record section names, else every local one that feeds a
/// connection (each port once), and starts the recorder. `on_critical_failure` is called (from
/// the recorder's thread) with what failed when a critical recording fails. Throws SetupError.
Recording StartRecording(const ValidatedDeployment& v, const LocalInstances& local, const RunOptions& options,
                         const std::string& output_dir, std::function<void(const std::string&)> on_critical_failure);

}  // namespace rsoi::framework
