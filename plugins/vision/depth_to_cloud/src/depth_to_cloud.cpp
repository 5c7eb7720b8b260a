// depth_to_cloud: a depth image back-projected through the pinhole model. See README.md.
#include <cmath>
#include <cstring>
#include <memory>
#include <random>

#include <rsoi/msg/camera_model.hpp>
#include <rsoi/rsoi.hpp>

namespace {

class DepthToCloud final : public rsoi::Component {
 public:
  DepthToCloud()
      : depth_(DeclareInput<rsoi::msg::Image>("depth", {.units = "m", .doc = "Depth, 32FC1."})),
        info_(DeclareInput<rsoi::msg::CameraInfo>("camera_info",
                                                  {.units = "px", .doc = "The depth image's camera (P, R)."})),
        stereo_(DeclareInput<rsoi::msg::StereoImage>("stereo", {.doc = "Colour (left image).", .required = false})),
        cloud_(DeclareOutput<rsoi::msg::PointCloud>("cloud", {.units = "m", .doc = "Camera-frame cloud."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    noise_ = config.Get<double>("noise_std_m");
    stride_ = config.Get<int>("stride");
    seed_ = config.Get<std::uint64_t>("seed", seed());
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    rng_.seed(seed_);
    gauss_.reset();
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    if (depth_.Read() != rsoi::ReadStatus::kNew || !rsoi::IsFresh(info_.Read())) return rsoi::StepResult::kOk;
    const rsoi::msg::Image& depth = depth_.value();
    const rsoi::msg::CameraInfo& info = info_.value();
    if (depth.empty() || depth.encoding != "32FC1" || !rsoi::msg::PinholeCameraModel::Check(info).empty()) {
      return rsoi::StepResult::kOk;
    }
    // A depth image is rectified: its rays come from P; R^T turns them into the camera frame.
    const rsoi::msg::PinholeCameraModel camera(info);
    const rsoi::msg::Image* colour = nullptr;
    if (rsoi::IsFresh(stereo_.Read())) {
      const auto& left = stereo_.value().left;
      if (!left.empty() && left.encoding == "rgb8" && left.width == depth.width && left.height == depth.height)
        colour = &left;
    }
    auto out = std::make_shared<rsoi::msg::PointCloudData>();
    const auto w = static_cast<int>(depth.width), h = static_cast<int>(depth.height);
    for (int r = 0; r < h; r += stride_) {
      for (int c = 0; c < w; c += stride_) {
        float z = 0.0f;
        std::memcpy(
            &z, depth.data->data() + static_cast<std::size_t>(r) * depth.stride + 4u * static_cast<std::size_t>(c), 4);
        if (!(z > 0.0f) || !std::isfinite(z)) continue;
        const double d = z + (noise_ > 0.0 ? noise_ * gauss_(rng_) : 0.0);
        const Eigen::Vector3d xyz = camera.RectifiedToCamera(
            d * camera.ProjectPixelTo3dRay(Eigen::Vector2d(static_cast<double>(c), static_cast<double>(r))));
        out->xyz.push_back(xyz.cast<float>());
        out->row.push_back(r);
        out->col.push_back(c);
        if (colour) {
          const std::uint8_t* p =
              colour->data->data() + static_cast<std::size_t>(r) * colour->stride + 3u * static_cast<std::size_t>(c);
          out->rgb.push_back({p[0], p[1], p[2]});
        }
      }
    }
    rsoi::msg::PointCloud msg;
    msg.header = depth.header;
    msg.data = std::move(out);
    cloud_.Write(msg);
    return rsoi::StepResult::kOk;
  }

 private:
  rsoi::InputPort<rsoi::msg::Image>& depth_;
  rsoi::InputPort<rsoi::msg::CameraInfo>& info_;
  rsoi::InputPort<rsoi::msg::StereoImage>& stereo_;
  rsoi::OutputPort<rsoi::msg::PointCloud>& cloud_;
  double noise_ = 0.0;
  int stride_ = 1;
  std::uint64_t seed_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

}  // namespace

RSOI_PLUGIN(DepthToCloud, "depth_to_cloud", "1.0.0")
