#include "loader/library.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <string_view>

#include <fmt/ranges.h>
#include <boost/dll/shared_library.hpp>

#include "common/text.hpp"
#include "rsoi/plugin.hpp"

namespace rsoi::framework {

namespace fs = std::filesystem;

struct PluginLibrary::Impl {
  boost::dll::shared_library lib;
  const PluginDescriptor* descriptor = nullptr;
  std::string name;
  std::string version;
};

bool PluginLibrariesStayLoaded() {
  static const bool keep = [] {
    const char* v = std::getenv("RSOI_KEEP_PLUGINS_LOADED");
    return v != nullptr && *v != '\0' && std::string_view(v) != "0";
  }();
  return keep;
}

PluginLibrary::PluginLibrary(fs::path path) : path_(std::move(path)), impl_(std::make_unique<Impl>()) {}
PluginLibrary::~PluginLibrary() = default;

const std::string& PluginLibrary::name() const { return impl_->name; }
const std::string& PluginLibrary::version() const { return impl_->version; }
std::uint32_t PluginLibrary::abi_version() const { return impl_->descriptor->abi_version; }

std::shared_ptr<PluginLibrary> PluginLibrary::LoadFile(const fs::path& library) {
  const std::string where = library.string();
  if (!fs::exists(library)) throw LoadError(where + ": no such library");
  std::shared_ptr<PluginLibrary> self(new PluginLibrary(library));
  boost::dll::fs::error_code ec;
  self->impl_->lib.load(boost::dll::fs::path(library.string()),
                        boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local, ec);
  if (ec) throw LoadError(where + ": cannot be loaded: " + ec.message());
  // For leak checkers (scripts/check's ASan run): the library, and so what it links, stays loaded
  // to the end, so that LeakSanitizer's scan at exit still reaches the one-time allocations of the
  // third-party libraries a plugin pulls in (libgomp, libpixman, libgcrypt through OpenCV) instead
  // of reporting them as leaks in modules no longer there. RTLD_NOLOAD: the same handle, marked.
  if (PluginLibrariesStayLoaded()) (void)dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NOLOAD | RTLD_NODELETE);
  auto& lib = self->impl_->lib;
  if (!lib.has("rsoi_plugin_abi_version") || !lib.has("rsoi_plugin_descriptor")) {
    throw LoadError(where +
                    " is not an RSOI plugin: it exports no rsoi_plugin_abi_version/rsoi_plugin_descriptor "
                    "(use RSOI_PLUGIN once in its sources)");
  }
  // The ABI version is read before anything else in the library is called.
  const std::uint32_t abi = lib.get<const std::uint32_t>("rsoi_plugin_abi_version");
  if (abi != RSOI_SDK_ABI_VERSION) {
    throw LoadError(where + " was built for plugin ABI version " + std::to_string(abi) +
                    " but this runtime has ABI version " + std::to_string(RSOI_SDK_ABI_VERSION) +
                    "; rebuild the plugin against this SDK");
  }
  const PluginDescriptor* d = lib.get<const PluginDescriptor*()>("rsoi_plugin_descriptor")();
  if (d == nullptr || d->abi_version != abi || d->descriptor_size != sizeof(PluginDescriptor) || d->create == nullptr) {
    throw LoadError(where + " has a malformed plugin descriptor");
  }
  self->impl_->descriptor = d;
  self->impl_->name = d->name != nullptr ? d->name : "";
  self->impl_->version = d->version != nullptr ? d->version : "";
  return self;
}

std::shared_ptr<PluginLibrary> PluginLibrary::Load(const PluginInfo& info) {
  if (!fs::exists(info.library_path)) {
    throw LoadError("plugin " + Quote(info.name) + ": library " + info.library_path.string() + " named by " +
                    info.manifest_path.string() + " does not exist (was it built?)");
  }
  auto self = LoadFile(info.library_path);
  const std::string where = info.library_path.string();
  if (self->name() != info.name) {
    throw LoadError(where + " registers plugin " + Quote(self->name()) + " but " + info.manifest_path.string() +
                    " names it " + Quote(info.name));
  }
  const auto diffs = ComparePorts(self->CompiledPorts(), info.ports);
  if (!diffs.empty()) {
    throw LoadError(where + ": compiled-in ports differ from " + info.manifest_path.string() + ": " +
                    fmt::format("{}", fmt::join(diffs, "; ")));
  }
  return self;
}

std::unique_ptr<Component> PluginLibrary::Create() const {
  std::unique_ptr<Component> c;
  try {
    c = impl_->descriptor->create();
  } catch (const std::exception& e) {
    throw LoadError(path_.string() + ": the constructor of plugin " + Quote(impl_->name) + " threw: " + e.what());
  } catch (...) {
    throw LoadError(path_.string() + ": the constructor of plugin " + Quote(impl_->name) +
                    " threw a non-standard exception");
  }
  if (!c) throw LoadError(path_.string() + ": the factory of plugin " + Quote(impl_->name) + " returned null");
  return c;
}

PortInfo ToPortInfo(const PortSpec& spec) {
  PortInfo p;
  p.name = spec.name;
  p.direction = spec.direction;
  p.type = spec.FullType();
  p.units = spec.options.units;
  p.doc = spec.options.doc;
  p.required = spec.direction == PortDirection::kInput && spec.options.required;
  return p;
}

std::vector<PortInfo> PluginLibrary::CompiledPorts() const {
  const auto c = Create();
  std::vector<PortInfo> ports;
  for (const auto& p : c->ports()) ports.push_back(ToPortInfo(p->spec()));
  return ports;
}

// Direction, type, units (exact strings; a unit mismatch is named by its JSON pointer in
// `declared`, which is plugin.json's "ports" in order) and whether an input is required.
std::vector<std::string> ComparePorts(const std::vector<PortInfo>& compiled, const std::vector<PortInfo>& declared) {
  std::vector<std::string> diffs;
  auto find = [](const std::vector<PortInfo>& v, const std::string& n) -> const PortInfo* {
    for (const auto& p : v) {
      if (p.name == n) return &p;
    }
    return nullptr;
  };
  for (const auto& c : compiled) {
    const PortInfo* d = find(declared, c.name);
    if (d == nullptr) {
      diffs.push_back("port " + Quote(c.name) + " (" + std::string(ToString(c.direction)) + ", " + c.type +
                      ") is compiled in but missing from plugin.json");
      continue;
    }
    const auto index = static_cast<std::size_t>(d - declared.data());  // its place in plugin.json's "ports"
    if (d->direction != c.direction) {
      diffs.push_back("port " + Quote(c.name) + " is an " + std::string(ToString(c.direction)) +
                      " in the library but an " + std::string(ToString(d->direction)) + " in plugin.json");
    }
    if (d->type != c.type) {
      diffs.push_back("port " + Quote(c.name) + " has type " + c.type + " in the library but " + d->type +
                      " in plugin.json");
    }
    if (d->units != c.units) {
      diffs.push_back("/ports/" + std::to_string(index) + "/units: expected " + Quote(c.units) + " (port " +
                      Quote(c.name) + "'s units in the library), got " + Quote(d->units));
    }
    if (d->required != c.required) {
      diffs.push_back("port " + Quote(c.name) + " is " + (c.required ? "required" : "optional") +
                      " in the library but " + (d->required ? "required" : "optional") + " in plugin.json");
    }
  }
  for (const auto& d : declared) {
    if (find(compiled, d.name) == nullptr) {
      diffs.push_back("port " + Quote(d.name) + " is in plugin.json but the library does not declare it");
    }
  }
  return diffs;
}

}  // namespace rsoi::framework
