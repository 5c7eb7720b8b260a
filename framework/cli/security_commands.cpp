// rsoi security init | issue | sign: the DDS Security files of a deployment (framework/security).
#include <iostream>

#include "cli/commands.hpp"
#include "exec/run_options.hpp"
#include "manifest/manifest.hpp"
#include "security/security.hpp"

namespace rsoi::framework::cli {

namespace {

std::optional<ValidatedDeployment> Load(const std::string& manifest, const CommonOptions& common, std::ostream& err) {
  ValidationOptions opts;
  opts.plugin_path = common.plugin_path;
  opts.search_default_paths = common.default_plugin_path;
  opts.duration_s = 1.0;  // the documents need no duration
  const auto file = ResolveManifest(manifest, err);
  if (!file) return std::nullopt;
  Diagnostics d;
  auto v = ValidateManifest(*file, opts, d);
  if (!v) {
    for (const auto& x : d) err << x.ToString() << "\n";
  }
  return v;
}

security::InitOptions Options(const SecurityArgs& a) {
  security::InitOptions o;
  o.out = a.out;
  o.domain_id = a.domain_id;
  o.partition = a.partition;
  o.validity.days = a.days;
  o.validity.backdate_days = a.backdate_days;
  return o;
}

}  // namespace

int SecurityInit(const SecurityArgs& a, const CommonOptions& common, std::ostream& out, std::ostream& err) {
  auto v = Load(a.manifest, common, err);
  if (!v) return static_cast<int>(ExitCode::kSetup);
  try {
    security::Init(*v, Options(a), out);
  } catch (const security::PkiError& e) {
    err << "rsoi security init: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kSetup);
  }
  out << "run each process with: rsoi run " << a.manifest << " --process PROCESS --security " << a.out << "\n";
  return 0;
}

int SecurityIssue(const SecurityArgs& a, const CommonOptions& common, std::ostream& out, std::ostream& err) {
  auto v = Load(a.manifest, common, err);
  if (!v) return static_cast<int>(ExitCode::kSetup);
  try {
    security::Issue(*v, a.process, Options(a), out);
  } catch (const security::PkiError& e) {
    err << "rsoi security issue: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kSetup);
  }
  return 0;
}

int SecuritySign(const std::string& dir, std::ostream& out, std::ostream& err) {
  try {
    security::Sign(dir, out);
  } catch (const security::PkiError& e) {
    err << "rsoi security sign: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kSetup);
  }
  return 0;
}

}  // namespace rsoi::framework::cli
