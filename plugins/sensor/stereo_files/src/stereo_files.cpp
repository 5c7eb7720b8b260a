// stereo_files: rectified stereo pairs (and optional ground-truth disparity) from image files,
// published like a stereo camera. See README.md.
#include <glob.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <rsoi/rsoi.hpp>

#include "rsoi/stereo/calibration.hpp"

namespace {

namespace fs = std::filesystem;
using Buffer = std::shared_ptr<const std::vector<std::uint8_t>>;

struct Frame {
  Buffer left, right, ground_truth;
};

class StereoFiles final : public rsoi::Component {
 public:
  StereoFiles()
      : stereo_(DeclareOutput<rsoi::msg::StereoImage>("stereo", {.units = "", .doc = "Rectified pair from files."})),
        camera_info_(DeclareOutput<rsoi::msg::CameraInfo>(
            "camera_info", {.units = "px, m", .doc = "The rectified left camera from config."})),
        ground_truth_(DeclareOutput<rsoi::msg::Image>(
            "ground_truth", {.units = "px", .doc = "Ground-truth disparity, 32FC1, 0 = unknown."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    frames_.clear();
    const auto left = Files(config, "left");
    const auto right = Files(config, "right");
    if (right.size() != left.size()) {
      config.Fail("right", "expected as many files as \"left\" (" + std::to_string(left.size()) + "), got " +
                               std::to_string(right.size()));
    }
    std::vector<std::string> truth;
    if (config.Has("ground_truth")) {
      truth = Files(config, "ground_truth");
      if (truth.size() != left.size()) {
        config.Fail("ground_truth", "expected as many files as \"left\" (" + std::to_string(left.size()) + "), got " +
                                        std::to_string(truth.size()));
      }
    }
    mono_ = config.Get<std::string>("encoding") == "mono8";
    const double scale = config.Get<double>("ground_truth_scale");
    cv::Size size;
    for (std::size_t i = 0; i < left.size(); ++i) {
      Frame f;
      f.left = Decode(config, "left", left[i], size);
      f.right = Decode(config, "right", right[i], size);
      if (!truth.empty()) f.ground_truth = DecodeTruth(config, truth[i], size, scale);
      frames_.push_back(std::move(f));
    }
    size_ = size;
    info_ = CameraInfo(config, size);
    stereo_msg_ = {};
    const std::string left_frame = config.Get<std::string>("frame_id");
    stereo_msg_.header.frame_id = left_frame;
    for (rsoi::msg::Image* im : {&stereo_msg_.left, &stereo_msg_.right}) {
      im->width = static_cast<std::uint32_t>(size.width);
      im->height = static_cast<std::uint32_t>(size.height);
      im->stride = im->width * (mono_ ? 1u : 3u);
      im->encoding = mono_ ? "mono8" : "rgb8";
    }
    stereo_msg_.left.header.frame_id = left_frame;
    stereo_msg_.right.header.frame_id = config.Get<std::string>("right_frame_id");
    info_.header.frame_id = left_frame;
    truth_msg_ = {};
    truth_msg_.header.frame_id = left_frame;
    truth_msg_.width = static_cast<std::uint32_t>(size.width);
    truth_msg_.height = static_cast<std::uint32_t>(size.height);
    truth_msg_.stride = truth_msg_.width * 4u;
    truth_msg_.encoding = "32FC1";
    loop_ = config.Get<bool>("loop");
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    next_ = 0;
    seq_ = 0;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    if (next_ >= frames_.size()) {
      if (!loop_) return rsoi::StepResult::kOk;
      next_ = 0;
    }
    const Frame& f = frames_[next_++];
    ++seq_;
    for (rsoi::msg::Header* h : {&stereo_msg_.header, &stereo_msg_.left.header, &stereo_msg_.right.header,
                                 &info_.header, &truth_msg_.header}) {
      h->stamp_ns = Now();
      h->seq = seq_;
    }
    stereo_msg_.left.data = f.left;
    stereo_msg_.right.data = f.right;
    stereo_.Write(stereo_msg_);
    camera_info_.Write(info_);
    if (f.ground_truth) {
      truth_msg_.data = f.ground_truth;
      ground_truth_.Write(truth_msg_);
    }
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnCleanup() override {
    frames_.clear();
    stereo_msg_ = {};
    truth_msg_ = {};
    return rsoi::CallbackReturn::kSuccess;
  }

 private:
  // A glob pattern (sorted matches) or a list of files, each resolved with FindDataFile.
  std::vector<std::string> Files(const rsoi::Config& config, const char* key) const {
    std::vector<std::string> out;
    const bool is_list = config.Get<rsoi::Config>(key).Dump().starts_with("[");
    try {
      if (is_list) {
        for (const auto& f : config.Get<std::vector<std::string>>(key)) out.push_back(FindDataFile(f));
        return out;
      }
      const std::string pattern = config.Get<std::string>(key);
      if (pattern.find_first_of("*?[") == std::string::npos) return {FindDataFile(pattern)};
      fs::path p(pattern);
      if (p.is_relative()) {
        const fs::path parent = p.parent_path();
        p = fs::path(FindDataFile(parent.empty() ? "." : parent.string())) / p.filename();
      }
      glob_t g{};
      if (glob(p.c_str(), 0, nullptr, &g) == 0) {
        for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
      }
      globfree(&g);
      std::sort(out.begin(), out.end());
      if (out.empty()) config.Fail(key, "expected the pattern to match image files, matched none: " + p.string());
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const rsoi::ConfigError*>(&e) != nullptr) throw;
      config.Fail(key, e.what());
    }
    return out;
  }

  Buffer Decode(const rsoi::Config& config, const char* key, const std::string& file, cv::Size& size) const {
    cv::Mat image = cv::imread(file, mono_ ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    if (image.empty()) config.Fail(key, "cannot read the image " + file);
    if (!mono_) cv::cvtColor(image, image, cv::COLOR_BGR2RGB);
    CheckSize(config, key, file, image.size(), size);
    return std::make_shared<const std::vector<std::uint8_t>>(image.datastart, image.dataend);
  }

  static Buffer DecodeTruth(const rsoi::Config& config, const std::string& file, cv::Size& size, double scale) {
    const cv::Mat raw = cv::imread(file, cv::IMREAD_UNCHANGED);
    if (raw.empty() || raw.channels() != 1 || (raw.depth() != CV_8U && raw.depth() != CV_16U)) {
      config.Fail("ground_truth", "expected a one-channel 8- or 16-bit image, cannot use " + file);
    }
    CheckSize(config, "ground_truth", file, raw.size(), size);
    cv::Mat d;
    raw.convertTo(d, CV_32F, scale);
    auto buffer = std::make_shared<std::vector<std::uint8_t>>(d.total() * sizeof(float));
    std::memcpy(buffer->data(), d.data, buffer->size());
    return buffer;
  }

  static void CheckSize(const rsoi::Config& config, const char* key, const std::string& file, cv::Size got,
                        cv::Size& size) {
    if (size.empty()) size = got;
    if (got != size) {
      config.Fail(key, "expected " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                           " like the first image, got " + std::to_string(got.width) + "x" +
                           std::to_string(got.height) + " in " + file);
    }
  }

  rsoi::msg::CameraInfo CameraInfo(const rsoi::Config& config, cv::Size size) const {
    if (config.Has("calibration")) {
      try {
        const auto c = rsoi::stereo::LoadCalibration(FindDataFile(config.Get<std::string>("calibration")));
        if (c.image_size != size) config.Fail("calibration", "the calibration is for another image size");
        return c.LeftCameraInfo();
      } catch (const std::runtime_error& e) {
        if (dynamic_cast<const rsoi::ConfigError*>(&e) != nullptr) throw;
        config.Fail("calibration", e.what());
      }
    }
    if (!config.Has("focal_px")) config.Fail("focal_px", "expected a focal length (px) or a \"calibration\" file");
    if (!config.Has("baseline_m")) config.Fail("baseline_m", "expected a baseline (m) or a \"calibration\" file");
    const double f = config.Get<double>("focal_px");
    const double cx = config.Get<double>("cx", (size.width - 1) / 2.0);
    const double cy = config.Get<double>("cy", (size.height - 1) / 2.0);
    rsoi::msg::CameraInfo info;
    info.width = static_cast<std::uint32_t>(size.width);
    info.height = static_cast<std::uint32_t>(size.height);
    info.d.assign(5, 0.0);
    info.k = {f, 0, cx, 0, f, cy, 0, 0, 1};
    info.p = {f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0};
    info.baseline_m = config.Get<double>("baseline_m");
    return info;
  }

  rsoi::OutputPort<rsoi::msg::StereoImage>& stereo_;
  rsoi::OutputPort<rsoi::msg::CameraInfo>& camera_info_;
  rsoi::OutputPort<rsoi::msg::Image>& ground_truth_;
  std::vector<Frame> frames_;
  cv::Size size_;
  bool mono_ = false;
  bool loop_ = true;
  std::size_t next_ = 0;
  std::uint64_t seq_ = 0;
  rsoi::msg::StereoImage stereo_msg_;
  rsoi::msg::CameraInfo info_;
  rsoi::msg::Image truth_msg_;
};

}  // namespace

RSOI_PLUGIN(StereoFiles, "stereo_files", "1.0.0")
