#pragma once
/// @file
/// What the fuzz targets share: the libFuzzer entry point's declaration, and a scratch file for
/// the entry points that take a path (the manifest, phantom, calibration, trial and MCAP readers
/// read files, so the target writes the input to one and calls the reader as the CLI does).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace rsoi::fuzz {

/// A file of this process in the temporary directory ($TMPDIR), rewritten for every input and
/// removed at exit. `name` keeps the extension a reader may look at.
class ScratchFile {
 public:
  explicit ScratchFile(std::string_view name)
      : dir_(std::filesystem::temp_directory_path() / ("rsoi_fuzz_" + std::to_string(::getpid()))),
        path_(dir_ / std::string(name)) {
    std::filesystem::create_directories(dir_);
  }
  ~ScratchFile() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::filesystem::path& Write(const std::uint8_t* data, std::size_t size) {
    std::ofstream f(path_, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    return path_;
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path dir_;
  std::filesystem::path path_;
};

}  // namespace rsoi::fuzz
