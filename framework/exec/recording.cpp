#include "exec/recording.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <spdlog/spdlog.h>

#include "transport/transport.hpp"

namespace rsoi::framework {

namespace fs = std::filesystem;
using rsoi::detail::PortAccess;

Recording StartRecording(const ValidatedDeployment& v, const LocalInstances& local, const RunOptions& options,
                         const std::string& output_dir, std::function<void(const std::string&)> on_critical_failure) {
  const Manifest& m = v.manifest;
  Recording rec;
  if (!options.record && !m.record.present) return rec;
  // The manifest's record section, with what the command line gives on top.
  RecordOptions ro;
  if (m.record.present) {
    ro.path = (fs::path(output_dir) / m.record.file).string();
    for (const auto& p : m.record.ports) ro.ports.push_back(p.ToString());
    ro.compression = mcap::ParseCompression(m.record.compression);
    ro.chunk_size = m.record.chunk_kib * 1024;
    ro.queue_depth = m.record.queue_depth;
    ro.critical = m.record.critical;
  }
  if (options.record) {
    const RecordOptions& cli = *options.record;
    if (!cli.path.empty()) ro.path = cli.path;
    if (cli.compression_set) ro.compression = cli.compression;
    if (cli.chunk_size_set) ro.chunk_size = cli.chunk_size;
    ro.critical = ro.critical || cli.critical;
  }
  if (ro.path.empty()) return rec;
  // The output directory is made for a recording inside it; a --record path is taken as given.
  if (!options.record || options.record->path.empty()) fs::create_directories(fs::path(ro.path).parent_path());
  ro.lossless = m.clock == ClockKind::kSim;
  rec.critical = ro.critical;
  rec.path = ro.path;
  rec.recorder = std::make_unique<Recorder>(
      ro, [path = ro.path, critical = ro.critical, on_critical_failure](const std::string& what) {
        spdlog::error("recording {} failed: {}{}", path, what,
                      critical ? "; stopping (the recording is critical)" : "; the run goes on unrecorded");
        if (critical && on_critical_failure) on_critical_failure(what);
      });
  std::vector<Endpoint> ports;
  if (!ro.ports.empty()) {
    for (const auto& p : ro.ports) ports.push_back({p.substr(0, p.find('.')), p.substr(p.find('.') + 1)});
  } else {
    for (const auto& c : m.connections) ports.push_back(c.from);
  }
  std::set<std::string> tapped;
  for (const auto& e : ports) {
    if (e.instance == kRuntimeInstanceId) continue;
    Instance* inst = local.Find(e.instance);
    if (inst == nullptr || !tapped.insert(e.ToString()).second) continue;
    auto* out = dynamic_cast<OutputPortBase*>(inst->component().FindPort(e.port));
    const TypeOps* type = out ? PortAccess::DeclaredType(*out) : nullptr;
    if (type == nullptr || !Recorder::Recordable(*type)) {
      spdlog::warn("not recording {}: {} has neither a ROS 2 mapping nor a field list", e.ToString(),
                   type ? FullTypeName(type->name, type->version) : std::string("its type"));
      continue;
    }
    // The ring holds RecordOptions::queue_seconds of the port's writes (on-input ports: as 1 kHz).
    const TriggerSpec& trigger = v.trigger_of[inst->index()];
    const double rate = trigger.kind == TriggerSpec::Kind::kPeriodic ? trigger.rate_hz : 1000.0;
    PortAccess::AddWriter(*out, rec.recorder->AddStream(RosTopicName(e.instance, e.port), *type, rate));
  }
  std::ostringstream manifest_text;
  manifest_text << std::ifstream(m.path).rdbuf();
  try {
    rec.recorder->Start({{"version", RSOI_VERSION},
                         {"manifest_file", m.file},
                         {"manifest", manifest_text.str()},
                         {"clock", m.clock == ClockKind::kSim ? "sim" : "real"},
                         {"seed", std::to_string(m.seed)},
                         {"process", options.process}});
  } catch (const std::exception& e) {
    throw SetupError(Error(m.file, "", std::string("--record: ") + e.what()));
  }
  return rec;
}

}  // namespace rsoi::framework
