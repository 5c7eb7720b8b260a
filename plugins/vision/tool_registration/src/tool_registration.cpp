// vision/tool_registration: the camera-to-robot transform from the tool tip seen by the stereo
// camera while the robot moves it (hand-eye by Arun's rigid fit), and the local tissue frame
// from three touched points (Yamamoto 2011, 4.2.4). See README.md.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <rsoi/msg/camera_model.hpp>
#include <rsoi/registration/registration.hpp>
#include <rsoi/rsoi.hpp>

#include "tool_detector.hpp"

namespace {

namespace reg = rsoi::registration;
namespace tr = rsoi::tool_registration;

class ToolRegistration final : public rsoi::Component {
 public:
  ToolRegistration()
      : stereo_(DeclareInput<rsoi::msg::StereoImage>("stereo", {.units = "", .doc = "Rectified stereo video, rgb8."})),
        camera_info_(DeclareInput<rsoi::msg::CameraInfo>(
            "camera_info", {.units = "px, m", .doc = "Left camera (R, P) and baseline."})),
        tool_pose_(DeclareInput<rsoi::msg::Pose>("tool_pose",
                                                 {.units = "m", .doc = "Tool tip in the robot frame (measured_cp)."})),
        contact_(DeclareInput<rsoi::msg::ContactEvent>(
            "contact", {.units = "m",
                        .doc = "Contact events; the first three onsets are the local frame's points.",
                        .required = false})),
        camera_to_robot_(DeclareOutput<rsoi::msg::Transform>(
            "camera_to_robot", {.units = "m", .doc = "Pose of the left camera in the robot frame, once fitted."})),
        local_to_robot_(DeclareOutput<rsoi::msg::Transform>(
            "local_to_robot",
            {.units = "m", .doc = "Pose of the local tissue frame in the robot frame, once measured."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    detector_.max_chroma = config.Get<int>("tool_max_chroma");
    detector_.min_value = config.Get<int>("tool_min_value");
    detector_.min_area_px = config.Get<int>("tool_min_area_px");
    min_samples_ = config.Get<int>("min_samples");
    max_samples_ = config.Get<int>("max_samples");
    if (max_samples_ < min_samples_) config.Fail("max_samples", "expected max_samples >= min_samples");
    min_spacing_ = config.Get<double>("min_sample_spacing_m");
    max_motion_ = config.Get<double>("max_motion_m");
    min_spread_ = config.Get<double>("min_spread_m");
    local_from_contacts_ = config.Get<bool>("local_frame_from_contacts");
    local_separation_ = config.Get<double>("local_frame_min_separation_m");
    robot_frame_ = config.Get<std::string>("robot_frame_id");
    camera_frame_ = config.Get<std::string>("camera_frame_id");
    local_frame_ = config.Get<std::string>("local_frame_id");
    report_ = config.Get<std::string>("report");
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    camera_points_.clear();
    robot_points_.clear();
    touched_.clear();
    fit_.reset();
    local_.reset();
    last_pose_.reset();
    in_contact_ = false;
    rejected_ = 0;
    local_error_.clear();
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    ReadContacts();
    if (IsFresh(camera_info_.Read())) ReadCamera(camera_info_.value());
    const bool pose_fresh = IsFresh(tool_pose_.Read()) && tool_pose_.value().position.allFinite();
    if (stereo_.Read() == rsoi::ReadStatus::kNew && pose_fresh) Sample(tool_pose_.value().position);
    if (!pose_fresh) last_pose_.reset();
    const rsoi::TimeNs now = Now();
    if (fit_) {
      rsoi::msg::Transform t = reg::ToTransform(fit_->transform, robot_frame_, camera_frame_);
      t.header.stamp_ns = now;
      camera_to_robot_.Write(t);
    }
    if (local_) {
      rsoi::msg::Transform t = reg::ToTransform(*local_, robot_frame_, local_frame_);
      t.header.stamp_ns = now;
      local_to_robot_.Write(t);
    }
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    if (fit_) {
      Log(rsoi::LogLevel::kInfo, "camera registered from " + std::to_string(fit_->count) + " tool positions: rms " +
                                     std::to_string(fit_->rms_m * 1000.0) + " mm, max " +
                                     std::to_string(fit_->max_m * 1000.0) + " mm");
    } else {
      Log(rsoi::LogLevel::kWarn, "no camera registration: " + std::to_string(camera_points_.size()) +
                                     " usable tool positions of the " + std::to_string(min_samples_) + " needed");
    }
    if (!local_error_.empty()) Log(rsoi::LogLevel::kWarn, local_error_);
    if (!report_.empty()) WriteReport();
    return rsoi::CallbackReturn::kSuccess;
  }

 private:
  void ReadContacts() {
    if (!contact_.connected()) return;
    while (contact_.Read() == rsoi::ReadStatus::kNew) {
      const auto& c = contact_.value();
      if (c.in_contact && !in_contact_ && local_from_contacts_ && touched_.size() < 3 && c.location.allFinite() &&
          IsNewPoint(c.location)) {
        touched_.push_back(c.location);
        if (touched_.size() == 3) {
          try {
            local_ = reg::LocalFrameFromThreePoints(touched_[0], touched_[1], touched_[2]);
          } catch (const std::invalid_argument& e) {
            local_error_ = std::string("no local frame from the first three contacts: ") + e.what();
          }
        }
      }
      in_contact_ = c.in_contact;
    }
  }

  // A contact onset near an already measured point is the same touch again (a bounce), not a new point.
  bool IsNewPoint(const Eigen::Vector3d& p) const {
    for (const auto& q : touched_) {
      if ((p - q).norm() < local_separation_) return false;
    }
    return true;
  }

  // The stereo model of the newest CameraInfo; a refused one is logged once and not used.
  void ReadCamera(const rsoi::msg::CameraInfo& c) {
    if (model_ && c.k == info_.k && c.d == info_.d && c.r == info_.r && c.p == info_.p &&
        c.baseline_m == info_.baseline_m) {
      return;
    }
    const std::string why = rsoi::msg::StereoCameraModel::CheckLeft(c);
    if (!why.empty()) {
      if (why != refused_info_) Log(rsoi::LogLevel::kWarn, "camera_info ignored: " + why);
      refused_info_ = why;
      return;
    }
    info_ = c;
    model_ = rsoi::msg::StereoCameraModel::FromLeft(c);
  }

  void Sample(const Eigen::Vector3d& tip) {
    const bool still = last_pose_ && (tip - *last_pose_).norm() <= max_motion_;
    last_pose_ = tip;
    if (!still || in_contact_ || static_cast<int>(camera_points_.size()) >= max_samples_ || !model_) return;
    for (const auto& p : robot_points_) {
      if ((p - tip).norm() < min_spacing_) return;
    }
    const auto& s = stereo_.value();
    const auto l = Detect(s.left);
    const auto r = l ? Detect(s.right) : std::nullopt;
    if (!l || !r || std::abs(l->centroid.y() - r->centroid.y()) > 2.0) {
      ++rejected_;
      return;
    }
    // The tip's centroids are rectified pixels: triangulated with P (not K), then rotated into
    // the left camera frame, the frame camera_to_robot maps from.
    const auto p = model_->TriangulateToCamera(l->centroid, r->centroid);
    if (!p) {
      ++rejected_;
      return;
    }
    camera_points_.push_back(*p);
    robot_points_.push_back(tip);
    if (static_cast<int>(camera_points_.size()) < min_samples_ || reg::LineSpread(camera_points_) < min_spread_) return;
    try {
      fit_ = reg::FitRigid(camera_points_, robot_points_, min_spread_);
    } catch (const std::invalid_argument&) {
      // Degenerate so far (e.g. all samples on a line); more samples will come.
    }
  }

  std::optional<tr::Blob> Detect(const rsoi::msg::Image& image) const {
    if (image.empty() || image.encoding != "rgb8" || image.stride < 3 * image.width ||
        image.data->size() < static_cast<std::size_t>(image.stride) * image.height) {
      return std::nullopt;
    }
    const cv::Mat view(static_cast<int>(image.height), static_cast<int>(image.width), CV_8UC3,
                       const_cast<std::uint8_t*>(image.data->data()), image.stride);
    return tr::DetectTool(view, detector_);
  }

  void WriteReport() const {
    const std::string path = OutputPath(report_);
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
      Log(rsoi::LogLevel::kError, "cannot write " + path + ": " + std::strerror(errno));
      return;
    }
    std::fprintf(f, "{\n  \"samples\": %zu,\n  \"rejected_frames\": %llu", camera_points_.size(),
                 static_cast<unsigned long long>(rejected_));
    if (fit_) {
      const Eigen::Quaterniond q(fit_->transform.rotation());
      const Eigen::Vector3d t = fit_->transform.translation();
      std::fprintf(f,
                   ",\n  \"camera_to_robot\": {\"translation\": [%.9g, %.9g, %.9g], \"rotation_xyzw\": [%.9g, %.9g, "
                   "%.9g, %.9g]},"
                   "\n  \"rms_m\": %.6g,\n  \"max_m\": %.6g",
                   t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w(), fit_->rms_m, fit_->max_m);
    }
    if (local_) {
      const Eigen::Quaterniond q(local_->rotation());
      const Eigen::Vector3d t = local_->translation();
      std::fprintf(
          f,
          ",\n  \"local_to_robot\": {\"translation\": [%.9g, %.9g, %.9g], \"rotation_xyzw\": [%.9g, %.9g, %.9g, %.9g]}",
          t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    }
    std::fprintf(f, "\n}\n");
    std::fclose(f);
  }

  rsoi::InputPort<rsoi::msg::StereoImage>& stereo_;
  rsoi::InputPort<rsoi::msg::CameraInfo>& camera_info_;
  rsoi::InputPort<rsoi::msg::Pose>& tool_pose_;
  rsoi::InputPort<rsoi::msg::ContactEvent>& contact_;
  rsoi::OutputPort<rsoi::msg::Transform>& camera_to_robot_;
  rsoi::OutputPort<rsoi::msg::Transform>& local_to_robot_;

  tr::DetectorOptions detector_;
  int min_samples_ = 6;
  int max_samples_ = 40;
  double min_spacing_ = 0.003;
  double max_motion_ = 0.001;
  double min_spread_ = 0.005;
  bool local_from_contacts_ = true;
  double local_separation_ = 0.01;
  std::string robot_frame_;
  std::string camera_frame_;
  std::string local_frame_;
  std::string report_;

  rsoi::msg::CameraInfo info_;  // what model_ was built from
  std::optional<rsoi::msg::StereoCameraModel> model_;
  std::string refused_info_;
  std::vector<Eigen::Vector3d> camera_points_;
  std::vector<Eigen::Vector3d> robot_points_;
  std::vector<Eigen::Vector3d> touched_;
  std::optional<reg::RigidFit> fit_;
  std::optional<Eigen::Isometry3d> local_;
  std::optional<Eigen::Vector3d> last_pose_;
  bool in_contact_ = false;
  std::uint64_t rejected_ = 0;
  std::string local_error_;
};

}  // namespace

RSOI_PLUGIN(ToolRegistration, "tool_registration", "1.0.0")
