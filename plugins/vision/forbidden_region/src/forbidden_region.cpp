// forbidden_region: the forbidden-region point cloud from an image polygon (Yamamoto 2011,
// 4.2.8.1), transformed to the robot frame. See README.md.
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <rsoi/rsoi.hpp>

#include "region.hpp"

namespace {

namespace fr = rsoi::forbidden_region;

std::vector<Eigen::Vector2d> ReadPolygon(const rsoi::Config& config, const char* key) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& v : config.Get<std::vector<rsoi::Config>>(key)) {
    const auto xy = v.As<std::vector<double>>();
    out.emplace_back(xy.at(0), xy.at(1));
  }
  return out;
}

std::optional<Eigen::Isometry3d> ReadCameraPose(const rsoi::Config& config) {
  if (!config.Has("camera_pose")) return std::nullopt;
  const auto c = config.Get<rsoi::Config>("camera_pose");
  const bool explicit_form = c.Has("translation") || c.Has("rotation_wxyz");
  const bool look_at_form = c.Has("eye") || c.Has("target") || c.Has("up") || c.Has("phantom_origin_m");
  if (explicit_form == look_at_form) {
    config.Fail("camera_pose",
                "expected either {translation, rotation_wxyz} or {eye, target[, up, phantom_origin_m]}, got " +
                    std::string(explicit_form ? "keys of both forms" : "neither"));
  }
  if (explicit_form) {
    const auto q = c.Get<std::vector<double>>("rotation_wxyz");
    const Eigen::Quaterniond rot(q.at(0), q.at(1), q.at(2), q.at(3));
    if (!(rot.norm() > 1e-9)) c.Fail("rotation_wxyz", "expected a non-zero quaternion, got [0, 0, 0, 0]");
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = rot.normalized().toRotationMatrix();
    pose.translation() = c.Get<Eigen::Vector3d>("translation");
    return pose;
  }
  if (!c.Has("eye") || !c.Has("target")) c.Fail(c.Has("eye") ? "target" : "eye", "expected [x, y, z], got nothing");
  try {
    return fr::CameraInRobotFromLookAt(c.Get<Eigen::Vector3d>("eye"), c.Get<Eigen::Vector3d>("target"),
                                       c.Get<Eigen::Vector3d>("up", Eigen::Vector3d::UnitZ()),
                                       c.Get<Eigen::Vector3d>("phantom_origin_m", Eigen::Vector3d::Zero()));
  } catch (const std::invalid_argument& e) {
    c.Fail("eye", std::string("expected a valid look-at: ") + e.what());
  }
}

class ForbiddenRegion final : public rsoi::Component {
 public:
  ForbiddenRegion()
      : cloud_(
            DeclareInput<rsoi::msg::PointCloud>("cloud", {.units = "m", .doc = "Camera-frame cloud with row, col."})),
        registration_(DeclareInput<rsoi::msg::Transform>(
            "registration", {.units = "m", .doc = "Camera pose in the robot frame.", .required = false})),
        region_(DeclareOutput<rsoi::msg::PointCloud>("region",
                                                     {.units = "m", .doc = "Forbidden-region cloud, robot frame."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    roi_.emplace(ReadPolygon(config, "roi"));
    polygon_.emplace(ReadPolygon(config, "polygon"));
    const auto& v = polygon_->vertices();
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!roi_->Contains(v[i].x(), v[i].y())) {
        std::ostringstream s;
        s << "expected every vertex inside the region of interest, got vertex " << i << " [" << v[i].x() << ", "
          << v[i].y() << "] outside it";
        config.Fail("polygon", s.str());
      }
    }
    const auto configured = ReadCameraPose(config);
    has_configured_pose_ = configured.has_value();
    configured_pose_ = configured.value_or(Eigen::Isometry3d::Identity());
    once_ = config.Get<std::string>("update") == "once";
    frame_id_ = config.Get<std::string>("frame_id");
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    published_ = false;
    warned_ = warned_rowcol_ = false;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    bool have_pose = has_configured_pose_;
    Eigen::Isometry3d pose = configured_pose_;
    if (rsoi::IsFresh(registration_.Read())) {
      pose = registration_.value().ToIsometry();
      have_pose = true;
    }
    const auto status = cloud_.Read();
    if ((once_ && published_) || !rsoi::IsFresh(status) || !cloud_.value().data) return rsoi::StepResult::kOk;
    if (!have_pose) {
      if (!warned_)
        Log(rsoi::LogLevel::kWarn, "a cloud but no camera pose yet (no camera_pose config, no registration)");
      warned_ = true;
      return rsoi::StepResult::kOk;
    }
    if (status != rsoi::ReadStatus::kNew && !once_) return rsoi::StepResult::kOk;
    const auto& in = *cloud_.value().data;
    if (in.row.size() != in.size() || in.col.size() != in.size()) {
      // Cannot select by the image polygon: said once, nothing published.
      if (!warned_rowcol_)
        Log(rsoi::LogLevel::kWarn, "a cloud without row/col per point: no region can be selected from it");
      warned_rowcol_ = true;
      return rsoi::StepResult::kOk;
    }
    auto out = std::make_shared<rsoi::msg::PointCloudData>();
    const bool rgb = in.rgb.size() == in.size();
    const Eigen::Isometry3f t = pose.cast<float>();
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (!in.xyz[i].allFinite()) continue;
      const double x = in.col[i], y = in.row[i];
      if (!polygon_->Contains(x, y)) continue;
      out->xyz.push_back(t * in.xyz[i]);
      out->row.push_back(in.row[i]);
      out->col.push_back(in.col[i]);
      if (rgb) out->rgb.push_back(in.rgb[i]);
    }
    if (out->xyz.empty()) return rsoi::StepResult::kOk;  // nothing inside yet: wait for a better cloud
    rsoi::msg::PointCloud msg;
    msg.header.frame_id = frame_id_;
    msg.header.stamp_ns = Now();
    msg.header.seq = ++seq_;
    msg.data = std::move(out);
    region_.Write(msg);
    if (!published_) {
      Log(rsoi::LogLevel::kInfo,
          "forbidden region: " + std::to_string(msg.data->size()) + " of " + std::to_string(in.size()) + " points");
    }
    published_ = true;
    return rsoi::StepResult::kOk;
  }

 private:
  rsoi::InputPort<rsoi::msg::PointCloud>& cloud_;
  rsoi::InputPort<rsoi::msg::Transform>& registration_;
  rsoi::OutputPort<rsoi::msg::PointCloud>& region_;
  std::optional<fr::ImagePolygon> roi_, polygon_;
  bool has_configured_pose_ = false;
  Eigen::Isometry3d configured_pose_ = Eigen::Isometry3d::Identity();
  bool once_ = true;
  bool published_ = false;
  bool warned_ = false;
  bool warned_rowcol_ = false;
  std::string frame_id_;
  std::uint64_t seq_ = 0;
};

}  // namespace

RSOI_PLUGIN(ForbiddenRegion, "forbidden_region", "1.0.0")
