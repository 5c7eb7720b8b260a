#pragma once
/// @file
/// The instances this process runs, created from their plugins' libraries.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "exec/instance.hpp"
#include "manifest/manifest.hpp"

namespace rsoi::framework {

/// This process's instances, dense and in manifest order: a split deployment's other processes'
/// instances are not in the list (code that walks it never meets an instance that is not here).
/// Owns the plugin libraries, which outlive every component and every value their code made.
class LocalInstances {
 public:
  /// Loads the library of every instance of `process` ("" : every instance) and creates the
  /// components. Throws SetupError with one message per instance whose plugin does not load.
  static LocalInstances Load(const ValidatedDeployment& v, const std::string& process);

  LocalInstances() = default;
  LocalInstances(LocalInstances&&) noexcept = default;
  LocalInstances& operator=(LocalInstances&&) noexcept = default;
  LocalInstances(const LocalInstances&) = delete;
  LocalInstances& operator=(const LocalInstances&) = delete;
  ~LocalInstances();

  const std::vector<std::unique_ptr<Instance>>& list() const { return instances_; }
  std::size_t size() const { return instances_.size(); }
  /// The instance at this index of the manifest's instances; nullptr when another process runs it.
  Instance* AtManifestIndex(std::size_t index) const { return by_manifest_index_.at(index); }
  bool IsLocal(std::size_t manifest_index) const { return AtManifestIndex(manifest_index) != nullptr; }
  /// nullptr when no local instance has this id.
  Instance* Find(std::string_view id) const;
  /// Destroys the components (before the channels their ports are bound to); the libraries stay
  /// until this object goes.
  void DestroyComponents() { instances_.clear(); }

 private:
  std::vector<std::shared_ptr<PluginLibrary>> libraries_;  // declared first: destroyed last
  std::vector<std::unique_ptr<Instance>> instances_;
  std::vector<Instance*> by_manifest_index_;  // per manifest instance; nullptr: another process's
};

}  // namespace rsoi::framework
