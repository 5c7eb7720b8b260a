// rsoi-stereo-calibrate: finds a chessboard in stereo image pairs, calibrates both cameras and
// the pair with OpenCV, rectifies, and writes the calibration JSON that vision/stereo_reconstruction
// reads (config "calibration"). Prints the reprojection RMS.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "rsoi/stereo/calibration.hpp"

namespace fs = std::filesystem;

namespace {

// Files in `dir` whose names start with `prefix` and end with `suffix`, sorted by name.
std::vector<fs::path> Matching(const fs::path& dir, const std::string& prefix, const std::string& suffix) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.size() > prefix.size() + suffix.size() && name.starts_with(prefix) && name.ends_with(suffix)) {
      out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Stereo chessboard calibration (OpenCV): writes the JSON that vision/stereo_reconstruction reads"};
  std::vector<std::string> left_files, right_files;
  std::string dir, left_prefix = "left", right_prefix = "right", suffix = ".jpg", out;
  int cols = 9, rows = 6;
  double square = 0.025;
  bool json_summary = false;
  app.add_option("--left", left_files, "Left images, in pair order");
  app.add_option("--right", right_files, "Right images, same order as --left");
  app.add_option("--dir", dir,
                 "Instead of --left/--right: a directory holding <left-prefix>NN<suffix> and "
                 "<right-prefix>NN<suffix> pairs (matched by the part after the prefix)");
  app.add_option("--left-prefix", left_prefix, "With --dir")->capture_default_str();
  app.add_option("--right-prefix", right_prefix, "With --dir")->capture_default_str();
  app.add_option("--suffix", suffix, "With --dir")->capture_default_str();
  app.add_option("--cols", cols, "Inner corners per chessboard row")->capture_default_str()->check(CLI::Range(2, 100));
  app.add_option("--rows", rows, "Inner corners per chessboard column")
      ->capture_default_str()
      ->check(CLI::Range(2, 100));
  app.add_option("--square", square, "Chessboard square size (m)")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("-o,--out", out, "Calibration JSON to write")->required();
  app.add_flag("--json", json_summary, "Print the summary as JSON");
  CLI11_PARSE(app, argc, argv);

  try {
    std::vector<fs::path> left, right;
    if (!dir.empty()) {
      if (!left_files.empty() || !right_files.empty()) throw std::runtime_error("give either --dir or --left/--right");
      for (const auto& l : Matching(dir, left_prefix, suffix)) {
        const std::string tail = l.filename().string().substr(left_prefix.size());
        const fs::path r = fs::path(dir) / (right_prefix + tail);
        if (fs::exists(r)) {
          left.push_back(l);
          right.push_back(r);
        }
      }
      if (left.empty())
        throw std::runtime_error(dir + ": no " + left_prefix + "*" + suffix + " / " + right_prefix + "*" + suffix +
                                 " pairs");
    } else {
      left.assign(left_files.begin(), left_files.end());
      right.assign(right_files.begin(), right_files.end());
      if (left.empty()) throw std::runtime_error("no images: give --dir or --left/--right");
    }
    const rsoi::stereo::ChessboardOptions options{{cols, rows}, square};
    const auto detection = rsoi::stereo::DetectChessboards(left, right, options);
    const auto calibration = rsoi::stereo::CalibrateStereo(detection, options);
    rsoi::stereo::SaveCalibration(calibration, out);
    if (json_summary) {
      std::cout << "{\"pairs\": " << left.size() << ", \"pairs_used\": " << calibration.pairs_used
                << ", \"rms_px\": " << calibration.rms_px << ", \"left_rms_px\": " << calibration.left_rms_px
                << ", \"right_rms_px\": " << calibration.right_rms_px << ", \"baseline_m\": " << calibration.baseline_m
                << ", \"out\": \"" << out << "\"}\n";
    } else {
      std::cout << "pairs: " << left.size() << ", board found in both images of " << calibration.pairs_used << "\n";
      for (const auto& r : detection.rejected) std::cout << "  rejected (board not found in both): " << r << "\n";
      std::cout << "RMS reprojection error: left " << calibration.left_rms_px << " px, right "
                << calibration.right_rms_px << " px, stereo " << calibration.rms_px << " px\n"
                << "baseline: " << calibration.baseline_m << " m (square " << square << " m)\n"
                << "wrote " << out << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "rsoi-stereo-calibrate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
