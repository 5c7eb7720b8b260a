// Fuzz target: an MCAP file through ReadInfo and MessageReader (what `rsoi replay`, the
// mcap_player plugin and `rsoi record info` do). Bad input must throw rsoi::mcap::Error; any other
// exception escapes and is a finding.
#include "fuzz_support.hpp"
#include "rsoi/mcap/mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static rsoi::fuzz::ScratchFile file("recording.mcap");
  const std::string path = file.Write(data, size).string();
  try {
    (void)rsoi::mcap::ReadInfo(path);
  } catch (const rsoi::mcap::Error&) {
  }
  try {
    rsoi::mcap::MessageReader reader(path);
    rsoi::mcap::Message m;
    while (reader.Next(m)) {
    }
  } catch (const rsoi::mcap::Error&) {
  }
  return 0;
}
