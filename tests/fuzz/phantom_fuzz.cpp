// Fuzz target: an rsoi.phantom/1 file through Phantom::Load (what the tissue_phantom plugin and
// the scene tools call). Bad input must throw std::runtime_error with a message; any other
// exception escapes and is a finding.
#include <stdexcept>

#include "fuzz_support.hpp"
#include "rsoi/phantom/phantom.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static rsoi::fuzz::ScratchFile file("phantom.json");
  try {
    const auto p = rsoi::phantom::Phantom::Load(file.Write(data, size).string());
    (void)p.height();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
