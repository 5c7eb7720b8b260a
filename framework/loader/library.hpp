#pragma once
/// @file
/// Loading plugin libraries (Boost.DLL). The only part of RSOI that includes Boost.DLL.

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "loader/plugin_info.hpp"
#include "rsoi/component.hpp"

namespace rsoi::framework {

/// One clear sentence naming the library and what is wrong with it.
class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Whether plugin libraries stay loaded once released (RSOI_KEEP_PLUGINS_LOADED set and not "0"):
/// for leak checkers, which scan memory at exit (scripts/check's ASan run sets it).
bool PluginLibrariesStayLoaded();

/// A loaded plugin library. Components it creates hold a reference to it, so it is unloaded only
/// after the last of them is destroyed.
class PluginLibrary : public std::enable_shared_from_this<PluginLibrary> {
 public:
  /// Loads `info.library_path`, checks the ABI version before anything else, then the descriptor's
  /// name and the compiled-in ports against plugin.json. Throws LoadError.
  static std::shared_ptr<PluginLibrary> Load(const PluginInfo& info);
  /// Loads a library without a plugin.json (for `rsoi inspect` / conformance on a bare library).
  static std::shared_ptr<PluginLibrary> LoadFile(const std::filesystem::path& library);
  ~PluginLibrary();

  const std::string& name() const;
  const std::string& version() const;
  std::uint32_t abi_version() const;
  const std::filesystem::path& path() const { return path_; }

  /// A new component; throws LoadError if the factory throws or returns null.
  std::unique_ptr<Component> Create() const;
  /// The ports the compiled code declares (from a throwaway instance).
  std::vector<PortInfo> CompiledPorts() const;

 private:
  struct Impl;
  explicit PluginLibrary(std::filesystem::path path);
  std::filesystem::path path_;
  std::unique_ptr<Impl> impl_;
};

/// A component together with the library that made it, destroyed in that order.
struct LoadedComponent {
  std::shared_ptr<PluginLibrary> library;
  std::unique_ptr<Component> component;
  LoadedComponent() = default;
  LoadedComponent(LoadedComponent&&) = default;
  LoadedComponent& operator=(LoadedComponent&&) = default;
  ~LoadedComponent() { component.reset(); }
};

/// Differences between compiled-in ports and plugin.json, one phrase each; empty if they match.
std::vector<std::string> ComparePorts(const std::vector<PortInfo>& compiled, const std::vector<PortInfo>& declared);

PortInfo ToPortInfo(const PortSpec& spec);

}  // namespace rsoi::framework
