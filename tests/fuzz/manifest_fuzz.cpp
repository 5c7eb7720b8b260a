// Fuzz target: a manifest through all three validation stages (syntax, the manifest schema and
// the plugins' config schemas, graph semantics), with the real plugins' plugin.json files, as
// `rsoi validate FILE` runs them. Bad input must come back as diagnostics, never an exception.
#include <cstdlib>

#include "fuzz_support.hpp"
#include "manifest/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static rsoi::fuzz::ScratchFile file("manifest.json");
  static const rsoi::framework::ValidationOptions options = [] {
    rsoi::framework::ValidationOptions o;
    // Every plugin.json of the tree (the plugins and the test plugins the bad manifests of
    // tests/manifests/bad use), and nothing else: a fuzzed manifest's plugin_path adds its own
    // directories, as any manifest's does.
    const std::filesystem::path root = RSOI_SOURCE_DIR;
    o.plugin_path = {root / "plugins", root / "tests" / "plugins"};
    o.search_default_paths = false;
    return o;
  }();
  rsoi::framework::Diagnostics d;
  const auto v = rsoi::framework::ValidateManifest(file.Write(data, size), options, d);
  // A manifest either validates or says why.
  if (!v && d.empty()) std::abort();
  return 0;
}
