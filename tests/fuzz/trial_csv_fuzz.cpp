// Fuzz target: an rsoi.palpation_trial/1 CSV through ReadTrialCsv (rsoi-tissue-validate and the
// batch fits read these). Bad input must throw std::runtime_error (TrialFormatError) with a
// message; any other exception escapes and is a finding.
#include <stdexcept>

#include "fuzz_support.hpp"
#include "rsoi/tissue/trial.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static rsoi::fuzz::ScratchFile file("trial.csv");
  try {
    (void)rsoi::tissue::ReadTrialCsv(file.Write(data, size));
  } catch (const std::runtime_error&) {
  }
  return 0;
}
