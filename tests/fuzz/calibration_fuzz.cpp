// Fuzz target: a stereo calibration JSON (rsoi-stereo-calibrate's output) through
// LoadCalibration, then the CameraInfo messages made from it. Bad input must throw
// std::runtime_error with a message; any other exception escapes and is a finding.
#include <stdexcept>

#include "fuzz_support.hpp"
#include "rsoi/stereo/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static rsoi::fuzz::ScratchFile file("calibration.json");
  try {
    const auto c = rsoi::stereo::LoadCalibration(file.Write(data, size));
    (void)c.LeftCameraInfo();
    (void)c.RightCameraInfo();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
