#pragma once
/// @file
/// Plugin registration. A plugin source uses RSOI_PLUGIN once:
///
///     RSOI_PLUGIN(my_lab::ForceFilter, "force_filter", "1.2.0")
///
/// It exports, with C linkage (the symbols the runtime's Boost.DLL loader imports):
///   - `rsoi_plugin_abi_version`: the ABI version, read before anything else is touched;
///   - `rsoi_plugin_descriptor()`: name, version and a factory returning std::unique_ptr<Component>.
/// The compiled-in port list is what the factory's component declares in its constructor, which
/// must therefore be cheap and free of side effects (open devices in OnConfigure/OnActivate).

#include <cstdint>
#include <memory>

#include "rsoi/abi.hpp"
#include "rsoi/component.hpp"
#include "rsoi/export.hpp"

namespace rsoi {

struct PluginDescriptor {
  std::uint32_t abi_version;
  std::uint32_t descriptor_size;
  const char* name;
  const char* version;
  const char* sdk_version;
  std::unique_ptr<Component> (*create)();
};

}  // namespace rsoi

#define RSOI_PLUGIN(ComponentClass, name_literal, version_literal)                                  \
  extern "C" RSOI_EXPORT const std::uint32_t rsoi_plugin_abi_version = RSOI_PLUGIN_ABI_VERSION;     \
  extern "C" RSOI_EXPORT const ::rsoi::PluginDescriptor* rsoi_plugin_descriptor() {                 \
    static const ::rsoi::PluginDescriptor descriptor{                                               \
        RSOI_PLUGIN_ABI_VERSION,                                                                    \
        static_cast<std::uint32_t>(sizeof(::rsoi::PluginDescriptor)),                               \
        name_literal,                                                                               \
        version_literal,                                                                            \
        RSOI_SDK_VERSION_STRING,                                                                    \
        []() -> std::unique_ptr<::rsoi::Component> { return std::make_unique<ComponentClass>(); }}; \
    return &descriptor;                                                                             \
  }
