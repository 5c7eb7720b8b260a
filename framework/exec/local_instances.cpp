#include "exec/local_instances.hpp"

#include <map>

namespace rsoi::framework {

LocalInstances::~LocalInstances() {
  instances_.clear();  // components before the libraries that hold their code
  libraries_.clear();
}

LocalInstances LocalInstances::Load(const ValidatedDeployment& v, const std::string& process) {
  const Manifest& m = v.manifest;
  LocalInstances local;
  local.by_manifest_index_.assign(m.instances.size(), nullptr);
  std::map<std::string, std::shared_ptr<PluginLibrary>> libraries;
  Diagnostics problems;
  for (const auto& inst : m.instances) {
    if (!process.empty() && inst.process != process) continue;  // runs in another process
    const PluginInfo& info = *v.plugin_of[inst.index];
    try {
      auto& lib = libraries[info.name];
      if (!lib) lib = PluginLibrary::Load(info);
      LoadedComponent loaded;
      loaded.library = lib;
      loaded.component = lib->Create();
      local.instances_.push_back(std::make_unique<Instance>(inst, info, std::move(loaded)));
      local.by_manifest_index_[inst.index] = local.instances_.back().get();
    } catch (const LoadError& e) {
      problems.push_back(Error(m.file, inst.Pointer() + "/plugin", e.what()));
      libraries.erase(info.name);
    }
  }
  if (!problems.empty()) throw SetupError(problems);
  for (auto& [name, lib] : libraries) local.libraries_.push_back(lib);
  return local;
}

Instance* LocalInstances::Find(std::string_view id) const {
  for (const auto& i : instances_) {
    if (i->id() == id) return i.get();
  }
  return nullptr;
}

}  // namespace rsoi::framework
