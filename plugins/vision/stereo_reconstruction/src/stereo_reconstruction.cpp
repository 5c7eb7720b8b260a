// stereo_reconstruction: disparity and a point cloud of the region of interest from a stereo
// pair (SCIENCE §6). The image processing is rsoi_stereo's; this file maps ports and config to it.
// See README.md.
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>
#include <rsoi/msg/camera_model.hpp>
#include <rsoi/rsoi.hpp>

#include "rsoi/stereo/reconstruction.hpp"

namespace {

using rsoi::stereo::MatcherKind;
using rsoi::stereo::Reconstruction;
using rsoi::stereo::ReconstructionOptions;
using rsoi::stereo::RectifiedCamera;

int SgbmMode(const std::string& name) {
  if (name == "hh") return cv::StereoSGBM::MODE_HH;
  if (name == "sgbm_3way") return cv::StereoSGBM::MODE_SGBM_3WAY;
  if (name == "hh4") return cv::StereoSGBM::MODE_HH4;
  return cv::StereoSGBM::MODE_SGBM;
}

ReconstructionOptions ReadOptions(const rsoi::Config& c) {
  ReconstructionOptions o;
  auto& m = o.matcher;
  m.kind = c.Get<std::string>("matcher") == "sgbm" ? MatcherKind::kSemiGlobal : MatcherKind::kBlockMatching;
  m.block_size = c.Get<int>("block_size");
  if (m.block_size % 2 == 0) c.Fail("block_size", "expected an odd number, got " + std::to_string(m.block_size));
  m.min_disparity = c.Get<int>("min_disparity");
  m.max_disparity = c.Get<int>("max_disparity");
  if (m.max_disparity < m.min_disparity) {
    c.Fail("max_disparity", "expected >= min_disparity (" + std::to_string(m.min_disparity) + "), got " +
                                std::to_string(m.max_disparity));
  }
  m.lowpass_sigma = c.Get<double>("lowpass_sigma");
  m.prefilter_xsobel = c.Get<std::string>("prefilter") == "xsobel";
  m.prefilter_size = c.Get<int>("prefilter_size");
  if (m.prefilter_size % 2 == 0)
    c.Fail("prefilter_size", "expected an odd number, got " + std::to_string(m.prefilter_size));
  m.prefilter_cap = c.Get<int>("prefilter_cap");
  m.texture_threshold = c.Get<int>("texture_threshold");
  m.uniqueness_ratio = c.Get<int>("uniqueness_ratio");
  m.speckle_window = c.Get<int>("speckle_window");
  m.speckle_range = c.Get<int>("speckle_range");
  m.disp12_max_diff = c.Get<int>("lr_max_diff");
  m.full_width = c.Get<bool>("full_width");
  m.half_resolution_margin = c.Get<bool>("margin_half_resolution");
  m.sgbm_mode = SgbmMode(c.Get<std::string>("sgbm_mode"));
  m.sgbm_p1 = c.Get<int>("sgbm_p1");
  m.sgbm_p2 = c.Get<int>("sgbm_p2");
  if (m.sgbm_p2 != 0 && m.sgbm_p2 <= m.sgbm_p1) {
    c.Fail("sgbm_p2", "expected > sgbm_p1 (" + std::to_string(m.sgbm_p1) + "), got " + std::to_string(m.sgbm_p2));
  }
  o.interpolate = c.Get<bool>("interpolate");
  o.interpolation_distance = c.Get<int>("interpolation_distance_px");
  if (c.Has("roi")) {
    for (const auto& p : c.Get<std::vector<rsoi::Config>>("roi")) {
      const auto xy = p.As<std::vector<double>>();
      o.roi.emplace_back(cvRound(xy[0]), cvRound(xy[1]));
    }
  }
  return o;
}

/// A pooled, shared buffer: reused once every consumer has let go of it, else a new one.
template <class T>
std::shared_ptr<T> Acquire(std::vector<std::shared_ptr<T>>& pool) {
  for (auto& b : pool) {
    if (b.use_count() == 1) return b;
  }
  pool.push_back(std::make_shared<T>());
  return pool.back();
}

class StereoReconstruction final : public rsoi::Component {
 public:
  StereoReconstruction()
      : stereo_(DeclareInput<rsoi::msg::StereoImage>(
            "stereo", {.units = "", .doc = "Left/right images, rectified unless a calibration is configured."})),
        camera_info_(DeclareInput<rsoi::msg::CameraInfo>(
            "camera_info",
            {.units = "px, m", .doc = "The rectified left camera and the baseline.", .required = false})),
        cloud_(DeclareOutput<rsoi::msg::PointCloud>(
            "cloud", {.units = "m", .doc = "ROI points in the left camera frame with rgb, row and col."})),
        disparity_(DeclareOutput<rsoi::msg::Image>(
            "disparity", {.units = "px", .doc = "Disparity of the (rectified) left image, 32FC1, 0 = none."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    reconstruction_.reset();
    warned_.clear();
    std::optional<rsoi::stereo::StereoCalibration> calibration;
    if (config.Has("calibration")) {
      try {
        calibration = rsoi::stereo::LoadCalibration(FindDataFile(config.Get<std::string>("calibration")));
      } catch (const std::runtime_error& e) {
        config.Fail("calibration", e.what());
      }
    }
    const ReconstructionOptions options = ReadOptions(config);
    try {
      reconstruction_ = std::make_unique<Reconstruction>(options, calibration);
    } catch (const std::invalid_argument& e) {
      config.Fail("roi", e.what());
    }
    if (calibration) calibrated_camera_ = RectifiedCamera::FromCalibration(*calibration);
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    if (stereo_.Read() != rsoi::ReadStatus::kNew) return rsoi::StepResult::kOk;
    const rsoi::msg::StereoImage& pair = stereo_.value();
    std::optional<RectifiedCamera> camera = calibrated_camera_;
    if (!reconstruction_->calibration()) {
      if (!rsoi::IsFresh(camera_info_.Read())) return Skip("no camera_info yet (and no calibration configured)");
      const auto& info = camera_info_.value();
      if (info.width != pair.left.width || info.height != pair.left.height) {
        return Skip("camera_info is " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                    " but the images are " + std::to_string(pair.left.width) + "x" + std::to_string(pair.left.height));
      }
      for (double k : info.d) {
        if (k != 0.0) return Skip("camera_info has distortion: the pair is not rectified; configure \"calibration\"");
      }
      // P (not K) and the baseline of the SDK's stereo model; R^T back to the left camera frame.
      if (auto why = rsoi::msg::StereoCameraModel::CheckLeft(info); !why.empty()) return Skip(why);
      camera = RectifiedCamera::FromModel(rsoi::msg::StereoCameraModel::FromLeft(info));
    }
    cv::Mat left, right;
    if (auto why = Wrap(pair.left, left); !why.empty()) return Skip("left image: " + why);
    if (auto why = Wrap(pair.right, right); !why.empty()) return Skip("right image: " + why);
    if (pair.left.encoding != pair.right.encoding || left.size() != right.size()) {
      return Skip("left and right images differ in size or encoding");
    }
    if (pair.left.encoding == "bgr8") {
      cv::cvtColor(left, bgr_left_, cv::COLOR_BGR2RGB);
      cv::cvtColor(right, bgr_right_, cv::COLOR_BGR2RGB);
      left = bgr_left_;
      right = bgr_right_;
    }

    const auto disparity_buffer = Acquire(disparity_pool_);
    disparity_buffer->resize(left.total() * sizeof(float));
    cv::Mat disparity(left.size(), CV_32FC1, disparity_buffer->data());
    const auto cloud = Acquire(cloud_pool_);
    try {
      (void)reconstruction_->Process(left, right, *camera, disparity, *cloud);
    } catch (const std::invalid_argument& e) {
      return Skip(e.what());
    }

    rsoi::msg::Image d;
    d.header = pair.left.header;
    d.width = static_cast<std::uint32_t>(disparity.cols);
    d.height = static_cast<std::uint32_t>(disparity.rows);
    d.stride = d.width * static_cast<std::uint32_t>(sizeof(float));
    d.encoding = "32FC1";
    d.data = disparity_buffer;
    rsoi::msg::PointCloud c;
    c.header = pair.left.header;
    c.data = cloud;
    disparity_.Write(d);
    cloud_.Write(c);
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnCleanup() override {
    reconstruction_.reset();
    disparity_pool_.clear();
    cloud_pool_.clear();
    return rsoi::CallbackReturn::kSuccess;
  }

 private:
  // A frame that cannot be reconstructed publishes nothing; each distinct reason is logged once.
  rsoi::StepResult Skip(const std::string& why) {
    if (warned_.insert(why).second) Log(rsoi::LogLevel::kWarn, "frame skipped: " + why);
    return rsoi::StepResult::kOk;
  }

  // A cv::Mat header on the message's pixels (read only), or why it cannot be made.
  static std::string Wrap(const rsoi::msg::Image& image, cv::Mat& out) {
    int type = 0;
    std::uint32_t bpp = 0;
    if (image.encoding == "rgb8" || image.encoding == "bgr8") {
      type = CV_8UC3;
      bpp = 3;
    } else if (image.encoding == "mono8") {
      type = CV_8UC1;
      bpp = 1;
    } else {
      return "expected encoding rgb8, bgr8 or mono8, got \"" + image.encoding + "\"";
    }
    if (image.empty() || image.width < 2 || image.height < 2) return "empty";
    if (image.stride < image.width * bpp ||
        image.data->size() < static_cast<std::size_t>(image.stride) * image.height) {
      return "stride or buffer too small for " + std::to_string(image.width) + "x" + std::to_string(image.height);
    }
    // cv::Mat has no read-only header; the pixels are never written through it.
    out = cv::Mat(static_cast<int>(image.height), static_cast<int>(image.width), type,
                  const_cast<std::uint8_t*>(image.data->data()), image.stride);
    return "";
  }

  rsoi::InputPort<rsoi::msg::StereoImage>& stereo_;
  rsoi::InputPort<rsoi::msg::CameraInfo>& camera_info_;
  rsoi::OutputPort<rsoi::msg::PointCloud>& cloud_;
  rsoi::OutputPort<rsoi::msg::Image>& disparity_;
  std::unique_ptr<Reconstruction> reconstruction_;
  std::optional<RectifiedCamera> calibrated_camera_;
  std::vector<std::shared_ptr<std::vector<std::uint8_t>>> disparity_pool_;
  std::vector<std::shared_ptr<rsoi::msg::PointCloudData>> cloud_pool_;
  cv::Mat bgr_left_, bgr_right_;
  std::set<std::string> warned_;
};

}  // namespace

RSOI_PLUGIN(StereoReconstruction, "stereo_reconstruction", "1.0.0")
