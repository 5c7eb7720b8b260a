#include "rsoi/stereo/calibration.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace rsoi::stereo {
namespace {

using nlohmann::json;

template <int M, int N>
json ToJson(const cv::Matx<double, M, N>& m) {
  std::vector<double> v(m.val, m.val + M * N);
  return v;
}

json ToJson(const CameraModel& c, cv::Size size) {
  return {
      {"width", size.width}, {"height", size.height}, {"distortion_model", "plumb_bob"}, {"d", c.d}, {"k", ToJson(c.k)},
      {"r", ToJson(c.r)},    {"p", ToJson(c.p)}};
}

// Reads a fixed-size numeric array at `pointer`, failing with the file and pointer.
template <int M, int N>
cv::Matx<double, M, N> Matrix(const json& root, const std::string& pointer, const std::string& file) {
  const json::json_pointer ptr(pointer);
  if (!root.contains(ptr)) throw std::runtime_error(file + ": " + pointer + ": missing");
  const json& v = root.at(ptr);
  if (!v.is_array() || v.size() != static_cast<std::size_t>(M * N)) {
    throw std::runtime_error(file + ": " + pointer + ": expected an array of " + std::to_string(M * N) +
                             " numbers, got " + v.dump());
  }
  cv::Matx<double, M, N> m;
  for (int i = 0; i < M * N; ++i) {
    if (!v[static_cast<std::size_t>(i)].is_number()) {
      throw std::runtime_error(file + ": " + pointer + "/" + std::to_string(i) + ": expected a number, got " +
                               v[static_cast<std::size_t>(i)].dump());
    }
    m.val[i] = v[static_cast<std::size_t>(i)].get<double>();
  }
  return m;
}

/// An optional number at the top level: `fallback` when absent, an error naming it when not a
/// number (json::value would throw a type_error without the file).
double OptionalNumber(const json& root, const std::string& key, double fallback, const std::string& file) {
  const auto it = root.find(key);
  if (it == root.end()) return fallback;
  if (!it->is_number()) throw std::runtime_error(file + ": /" + key + ": expected a number, got " + it->dump());
  return it->get<double>();
}

/// A count in [lo, hi] from a number that must be a whole one (no cast of 1e300 to int).
int WholeNumber(double v, int lo, int hi, const std::string& where, const std::string& file) {
  if (!(v >= lo && v <= hi) || v != std::floor(v)) {
    throw std::runtime_error(file + ": " + where + ": expected a whole number from " + std::to_string(lo) + " to " +
                             std::to_string(hi) + ", got " + json(v).dump());
  }
  return static_cast<int>(v);
}

double Number(const json& root, const std::string& pointer, const std::string& file) {
  const json::json_pointer ptr(pointer);
  if (!root.contains(ptr) || !root.at(ptr).is_number()) {
    throw std::runtime_error(file + ": " + pointer + ": expected a number, got " +
                             (root.contains(ptr) ? root.at(ptr).dump() : std::string("nothing")));
  }
  return root.at(ptr).get<double>();
}

CameraModel ReadCamera(const json& root, const std::string& base, const std::string& file) {
  CameraModel c;
  c.k = Matrix<3, 3>(root, base + "/k", file);
  c.r = Matrix<3, 3>(root, base + "/r", file);
  c.p = Matrix<3, 4>(root, base + "/p", file);
  const json::json_pointer dptr(base + "/d");
  if (!root.contains(dptr) || !root.at(dptr).is_array())
    throw std::runtime_error(file + ": " + base + "/d: expected an array");
  for (const auto& x : root.at(dptr)) {
    if (!x.is_number()) throw std::runtime_error(file + ": " + base + "/d: expected numbers, got " + x.dump());
    c.d.push_back(x.get<double>());
  }
  return c;
}

std::array<double, 9> Array9(const cv::Matx33d& m) {
  std::array<double, 9> a{};
  for (int i = 0; i < 9; ++i) a[static_cast<std::size_t>(i)] = m.val[i];
  return a;
}

}  // namespace

namespace {

msg::CameraInfo CameraInfoOf(const CameraModel& m, cv::Size size, double baseline_m) {
  msg::CameraInfo info;
  info.width = static_cast<std::uint32_t>(size.width);
  info.height = static_cast<std::uint32_t>(size.height);
  info.d = m.d;
  info.k = Array9(m.k);
  info.r = Array9(m.r);
  for (int i = 0; i < 12; ++i) info.p[static_cast<std::size_t>(i)] = m.p.val[i];
  info.baseline_m = baseline_m;
  return info;
}

}  // namespace

msg::CameraInfo StereoCalibration::LeftCameraInfo() const { return CameraInfoOf(left, image_size, baseline_m); }

msg::CameraInfo StereoCalibration::RightCameraInfo() const { return CameraInfoOf(right, image_size, baseline_m); }

void SaveCalibration(const StereoCalibration& c, const std::filesystem::path& file) {
  const json j = {{"format", "rsoi.stereo_calibration/1"},
                  {"image_size", {c.image_size.width, c.image_size.height}},
                  {"left", ToJson(c.left, c.image_size)},
                  {"right", ToJson(c.right, c.image_size)},
                  {"rotation", ToJson(c.rotation)},
                  {"translation_m", {c.translation[0], c.translation[1], c.translation[2]}},
                  {"baseline_m", c.baseline_m},
                  {"rms_px", c.rms_px},
                  {"left_rms_px", c.left_rms_px},
                  {"right_rms_px", c.right_rms_px},
                  {"pairs_used", c.pairs_used},
                  {"square_size_m", c.square_size_m}};
  std::ofstream out(file);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(file.string() + ": cannot write the calibration");
}

StereoCalibration LoadCalibration(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw std::runtime_error(file + ": cannot open the stereo calibration");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(file + ": not JSON: " + e.what());
  } catch (const json::exception& e) {  // a number too large for a double ("1e999")
    throw std::runtime_error(file + ": not a valid stereo calibration: " + e.what());
  }
  StereoCalibration c;
  const auto size = Matrix<1, 2>(root, "/image_size", file);
  // 2 pixels at least (a camera model needs a centre), 100000 at most (no sensor is larger).
  c.image_size = {WholeNumber(size(0), 2, 100000, "/image_size/0", file),
                  WholeNumber(size(1), 2, 100000, "/image_size/1", file)};
  c.left = ReadCamera(root, "/left", file);
  c.right = ReadCamera(root, "/right", file);
  c.rotation = Matrix<3, 3>(root, "/rotation", file);
  const auto t = Matrix<1, 3>(root, "/translation_m", file);
  c.translation = {t(0), t(1), t(2)};
  c.baseline_m = Number(root, "/baseline_m", file);
  if (!(c.baseline_m > 0.0))
    throw std::runtime_error(file + ": /baseline_m: expected a number > 0, got " + std::to_string(c.baseline_m));
  if (!(c.left.p(0, 0) > 0.0)) throw std::runtime_error(file + ": /left/p/0: expected a focal length > 0");
  c.rms_px = OptionalNumber(root, "rms_px", 0.0, file);
  c.left_rms_px = OptionalNumber(root, "left_rms_px", 0.0, file);
  c.right_rms_px = OptionalNumber(root, "right_rms_px", 0.0, file);
  c.pairs_used = WholeNumber(OptionalNumber(root, "pairs_used", 0.0, file), 0, 1000000, "/pairs_used", file);
  c.square_size_m = OptionalNumber(root, "square_size_m", 0.0, file);
  return c;
}

ChessboardDetection DetectChessboards(const std::vector<std::filesystem::path>& left,
                                      const std::vector<std::filesystem::path>& right,
                                      const ChessboardOptions& options) {
  if (left.size() != right.size()) {
    throw std::runtime_error("expected as many right images as left ones, got " + std::to_string(left.size()) +
                             " left and " + std::to_string(right.size()) + " right");
  }
  ChessboardDetection out;
  const cv::TermCriteria subpix(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01);
  for (std::size_t i = 0; i < left.size(); ++i) {
    std::vector<cv::Point2f> corners[2];
    bool found = true;
    for (int cam = 0; cam < 2; ++cam) {
      const auto& file = cam == 0 ? left[i] : right[i];
      const cv::Mat gray = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
      if (gray.empty()) throw std::runtime_error(file.string() + ": cannot read the image");
      if (out.image_size.empty()) out.image_size = gray.size();
      if (gray.size() != out.image_size) {
        throw std::runtime_error(file.string() + ": expected " + std::to_string(out.image_size.width) + "x" +
                                 std::to_string(out.image_size.height) + " like the first image, got " +
                                 std::to_string(gray.cols) + "x" + std::to_string(gray.rows));
      }
      found = found && cv::findChessboardCorners(gray, options.inner_corners, corners[cam],
                                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      if (!found) break;
      cv::cornerSubPix(gray, corners[cam], {11, 11}, {-1, -1}, subpix);
    }
    const std::string name = left[i].filename().string() + "/" + right[i].filename().string();
    if (!found) {
      out.rejected.push_back(name);
      continue;
    }
    out.left.push_back(std::move(corners[0]));
    out.right.push_back(std::move(corners[1]));
    out.used.push_back(name);
  }
  return out;
}

StereoCalibration CalibrateStereo(const ChessboardDetection& det, const ChessboardOptions& options) {
  if (det.left.size() < 3) {
    throw std::runtime_error("stereo calibration needs the board in at least 3 pairs, found it in " +
                             std::to_string(det.left.size()));
  }
  std::vector<cv::Point3f> board;
  for (int r = 0; r < options.inner_corners.height; ++r) {
    for (int c = 0; c < options.inner_corners.width; ++c) {
      board.emplace_back(static_cast<float>(c * options.square_size_m), static_cast<float>(r * options.square_size_m),
                         0.0f);
    }
  }
  const std::vector<std::vector<cv::Point3f>> object(det.left.size(), board);
  StereoCalibration c;
  c.image_size = det.image_size;
  c.square_size_m = options.square_size_m;
  c.pairs_used = static_cast<int>(det.left.size());
  cv::Mat k1, d1, k2, d2, rvecs, tvecs;
  c.left_rms_px = cv::calibrateCamera(object, det.left, det.image_size, k1, d1, rvecs, tvecs);
  c.right_rms_px = cv::calibrateCamera(object, det.right, det.image_size, k2, d2, rvecs, tvecs);
  cv::Mat r, t, e, f;
  c.rms_px = cv::stereoCalibrate(object, det.left, det.right, k1, d1, k2, d2, det.image_size, r, t, e, f,
                                 cv::CALIB_USE_INTRINSIC_GUESS,
                                 cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(k1, d1, k2, d2, det.image_size, r, t, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0.0);
  c.left.k = cv::Matx33d(k1);
  c.right.k = cv::Matx33d(k2);
  c.left.d.assign(d1.begin<double>(), d1.end<double>());
  c.right.d.assign(d2.begin<double>(), d2.end<double>());
  c.left.r = cv::Matx33d(r1);
  c.right.r = cv::Matx33d(r2);
  c.left.p = cv::Matx34d(p1);
  c.right.p = cv::Matx34d(p2);
  c.rotation = cv::Matx33d(r);
  c.translation = cv::Vec3d(t);
  c.baseline_m = cv::norm(c.translation);
  return c;
}

}  // namespace rsoi::stereo
