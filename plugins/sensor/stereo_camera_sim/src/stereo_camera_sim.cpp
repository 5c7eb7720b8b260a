// stereo_camera_sim: a Bumblebee2-like rectified stereo camera looking at the tissue phantom,
// with ground-truth depth. See README.md.
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include <rsoi/rsoi.hpp>

#include "renderer.hpp"
#include "rsoi/camera_sim/pinhole.hpp"

namespace {

using rsoi::camera_sim::Pinhole;
using rsoi::stereo_camera_sim::StereoRenderer;

Eigen::Vector3d Rgb(const rsoi::Config& c, std::string_view key) {
  const Eigen::Vector3d v = c.Get<Eigen::Vector3d>(key);
  if (v.minCoeff() < 0.0 || v.maxCoeff() > 1.0) c.Fail(key, "expected colour components in [0, 1]");
  return v;
}

rsoi::msg::Image MakeImage(const Pinhole& cam, const std::string& encoding, std::uint32_t bytes_per_pixel) {
  rsoi::msg::Image image;
  image.width = static_cast<std::uint32_t>(cam.width);
  image.height = static_cast<std::uint32_t>(cam.height);
  image.stride = image.width * bytes_per_pixel;
  image.encoding = encoding;
  return image;
}

class StereoCameraSim final : public rsoi::Component {
 public:
  StereoCameraSim()
      : tool_pose_(DeclareInput<rsoi::msg::Pose>(
            "tool_pose", {.units = "m", .doc = "Tool tip pose in the robot frame.", .required = false})),
        stereo_(
            DeclareOutput<rsoi::msg::StereoImage>("stereo", {.units = "", .doc = "Rectified left/right rgb8 images."})),
        camera_info_(DeclareOutput<rsoi::msg::CameraInfo>(
            "camera_info", {.units = "px, m", .doc = "Left camera intrinsics, projection and the baseline."})),
        depth_(DeclareOutput<rsoi::msg::Image>(
            "depth",
            {.units = "m", .doc = "Ground-truth depth along the left optical axis, 32FC1, NaN where no surface."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    renderer_.reset();
    const rsoi::phantom::Phantom phantom = LoadPhantom(config);
    const int width = config.Get<int>("width");
    const int height = config.Get<int>("height");
    const double focal = config.Has("focal_px")
                             ? config.Get<double>("focal_px")
                             : rsoi::camera_sim::FocalFromFov(width, config.Get<double>("horizontal_fov_deg"));
    Eigen::Isometry3d pose;
    try {
      pose = rsoi::camera_sim::LookAt(config.Get<Eigen::Vector3d>("eye"), config.Get<Eigen::Vector3d>("target"),
                                      config.Get<Eigen::Vector3d>("up"));
    } catch (const std::invalid_argument& e) {
      config.Fail("eye", std::string("no camera pose from eye, target and up: ") + e.what());
    }
    rsoi::stereo_camera_sim::SceneOptions scene;
    scene.table = config.Get<bool>("table");
    scene.table_rgb = Rgb(config, "table_rgb");
    scene.max_range_m = config.Get<double>("max_range_m");
    scene.supersample = config.Get<int>("supersample");
    const Eigen::Vector3d light = config.Get<Eigen::Vector3d>("light_direction");
    if (light.norm() < 1e-9) config.Fail("light_direction", "expected a non-zero direction");
    scene.lighting = {light.normalized(), config.Get<double>("ambient"), config.Get<double>("diffuse")};
    const rsoi::stereo_camera_sim::Noise noise{config.Get<double>("noise_std"),
                                               config.Get<std::uint64_t>("seed", seed())};
    tool_.radius = config.Get<double>("tool_radius_m");
    tool_.rgb = Rgb(config, "tool_rgb");
    phantom_origin_ = config.Get<Eigen::Vector3d>("phantom_origin_m");
    const Pinhole left = rsoi::camera_sim::MakePinhole(width, height, focal, pose);
    const double baseline = config.Get<double>("baseline_m");
    renderer_ =
        std::make_unique<StereoRenderer>(phantom, left, baseline, scene, noise, config.Get<bool>("render_ahead"));

    const std::string left_frame = config.Get<std::string>("frame_id");
    const std::string right_frame = config.Get<std::string>("right_frame_id");
    info_ = rsoi::camera_sim::MakeCameraInfo(left, baseline);
    info_.header.frame_id = left_frame;
    stereo_msg_ = {};
    stereo_msg_.header.frame_id = left_frame;
    stereo_msg_.left = MakeImage(left, "rgb8", 3);
    stereo_msg_.left.header.frame_id = left_frame;
    stereo_msg_.right = MakeImage(left, "rgb8", 3);
    stereo_msg_.right.header.frame_id = right_frame;
    depth_msg_ = MakeImage(left, "32FC1", 4);
    depth_msg_.header.frame_id = left_frame;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    frame_ = 0;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    std::optional<rsoi::stereo_camera_sim::ToolTip> tool;
    if (tool_pose_.connected() && rsoi::IsFresh(tool_pose_.Read()) && tool_pose_.value().position.allFinite()) {
      tool = tool_;
      tool->center = tool_pose_.value().position - phantom_origin_;
    }
    // Let go of the last frame first, so the renderer can reuse its buffers if nobody else holds them.
    stereo_msg_.left.data.reset();
    stereo_msg_.right.data.reset();
    depth_msg_.data.reset();
    const auto frame = renderer_->Render(frame_, tool);
    ++frame_;
    const rsoi::TimeNs now = Now();
    for (rsoi::msg::Header* h : {&stereo_msg_.header, &stereo_msg_.left.header, &stereo_msg_.right.header,
                                 &info_.header, &depth_msg_.header}) {
      h->stamp_ns = now;
      h->seq = frame_;
    }
    stereo_msg_.left.data = frame.left;
    stereo_msg_.right.data = frame.right;
    depth_msg_.data = frame.depth;
    stereo_.Write(stereo_msg_);
    camera_info_.Write(info_);
    depth_.Write(depth_msg_);
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnCleanup() override {
    renderer_.reset();
    stereo_msg_ = {};
    depth_msg_ = {};
    return rsoi::CallbackReturn::kSuccess;
  }

 private:
  rsoi::phantom::Phantom LoadPhantom(const rsoi::Config& config) const {
    const std::string name = config.Get<std::string>("phantom");
    try {
      return rsoi::phantom::Phantom::Load(FindDataFile(name));
    } catch (const std::runtime_error& e) {
      config.Fail("phantom", e.what());
    }
  }

  rsoi::InputPort<rsoi::msg::Pose>& tool_pose_;
  rsoi::OutputPort<rsoi::msg::StereoImage>& stereo_;
  rsoi::OutputPort<rsoi::msg::CameraInfo>& camera_info_;
  rsoi::OutputPort<rsoi::msg::Image>& depth_;
  std::unique_ptr<StereoRenderer> renderer_;
  rsoi::stereo_camera_sim::ToolTip tool_;
  Eigen::Vector3d phantom_origin_ = Eigen::Vector3d::Zero();
  std::uint64_t frame_ = 0;
  rsoi::msg::StereoImage stereo_msg_;
  rsoi::msg::CameraInfo info_;
  rsoi::msg::Image depth_msg_;
};

}  // namespace

RSOI_PLUGIN(StereoCameraSim, "stereo_camera_sim", "1.0.0")
