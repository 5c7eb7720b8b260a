// overlay/stiffness_map: the HSL stiffness map of the palpated tissue on the stereo video
// (Yamamoto 2011, 2.4.2 and 4.2.7). See README.md.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <rsoi/msg/camera_model.hpp>
#include <rsoi/rsoi.hpp>
#include <rsoi/stiffness_map/stiffness_map.hpp>

namespace {

namespace sm = rsoi::stiffness_map;

struct Palpation {
  Eigen::Vector3d location = Eigen::Vector3d::Zero();  // robot frame, as the painted estimate gives it
  double stiffness = 0.0;
  bool painted = false;  // a usable estimate arrived (and, if asked, the estimator converged)
};

bool SameTransform(const rsoi::msg::Transform& a, const rsoi::msg::Transform& b) {
  return a.translation == b.translation && a.rotation.coeffs() == b.rotation.coeffs();
}

rsoi::msg::Image NewImage(const rsoi::msg::Header& header, int width, int height, const std::string& encoding,
                          int bytes_per_pixel, cv::Mat* view) {
  rsoi::msg::Image image;
  image.header = header;
  image.width = static_cast<std::uint32_t>(width);
  image.height = static_cast<std::uint32_t>(height);
  image.stride = static_cast<std::uint32_t>(width * bytes_per_pixel);
  image.encoding = encoding;
  // Not make_shared: its control block's typeinfo for vector<uint8_t> would be a default-visibility
  // symbol OpenCV's core also uses, and binding it here would keep this library from unloading.
  // A deleter of a type local to this file keeps the control block local too.
  std::shared_ptr<std::vector<std::uint8_t>> data(
      new std::vector<std::uint8_t>(static_cast<std::size_t>(image.stride) * image.height),
      [](std::vector<std::uint8_t>* p) { delete p; });
  *view = cv::Mat(height, width, bytes_per_pixel == 3 ? CV_8UC3 : CV_32FC2, data->data(), image.stride);
  image.data = std::move(data);
  return image;
}

class StiffnessMapOverlay final : public rsoi::Component {
 public:
  StiffnessMapOverlay()
      : estimate_(DeclareInput<rsoi::msg::TissueEstimate>(
            "estimate",
            {.units = "N/m^n, m", .doc = "Online tissue estimate: stiffness, contact, palpated point (robot frame)."})),
        stereo_(DeclareInput<rsoi::msg::StereoImage>("stereo", {.units = "", .doc = "Rectified stereo video, rgb8."})),
        camera_info_(DeclareInput<rsoi::msg::CameraInfo>(
            "camera_info", {.units = "px, m", .doc = "The left camera (R, P) and the stereo baseline."})),
        camera_to_robot_(DeclareInput<rsoi::msg::Transform>(
            "camera_to_robot", {.units = "m", .doc = "Pose of the left camera in the robot frame (registration)."})),
        local_to_robot_(DeclareInput<rsoi::msg::Transform>(
            "local_to_robot",
            {.units = "m",
             .doc = "Pose of the local tissue frame in the robot frame; the map lies in its x-y plane.",
             .required = false})),
        overlay_left_(DeclareOutput<rsoi::msg::Image>("overlay_left",
                                                      {.units = "", .doc = "Left video with the overlay, rgb8."})),
        overlay_right_(DeclareOutput<rsoi::msg::Image>("overlay_right",
                                                       {.units = "", .doc = "Right video with the overlay, rgb8."})),
        map_(DeclareOutput<rsoi::msg::Image>(
            "map", {.units = "", .doc = "The map texture alone with a colour bar, rgb8, +y up."})),
        map_values_(DeclareOutput<rsoi::msg::Image>("map_values",
                                                    {.units = "N/m^n, 1",
                                                     .doc = "Per texel of the region of interest: blended stiffness "
                                                            "and summed saturation, 32FC2, row 0 = smallest y."})),
        map_interpolated_(DeclareOutput<rsoi::msg::Image>(
            "map_interpolated", {.units = "N/m^n, 1",
                                 .doc = "Per texel as map_values: the palpations' piecewise-linear interpolant "
                                        "over their Delaunay triangulation and 1 inside it, 32FC2."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    style_.k_min = config.Get<double>("k_min");
    style_.k_max = config.Get<double>("k_max");
    if (!(style_.k_max > style_.k_min)) config.Fail("k_max", "expected k_max > k_min");
    style_.alpha = config.Get<double>("alpha");
    style_.cutoff = config.Get<double>("cutoff");
    adaptive_ = config.Get<std::string>("range") == "adaptive";
    use_index_ = config.Get<std::string>("stiffness_field") == "stiffness_index";
    wait_converged_ = config.Get<bool>("wait_for_converged");
    disc_radius_ = config.Get<double>("disc_radius_m");
    floor_ = config.Get<double>("floor");
    if (floor_ > style_.cutoff) config.Fail("floor", "expected floor <= cutoff (a circle is drawn out to the cutoff)");
    texel_ = config.Get<double>("texel_m");
    const std::vector<double> roi = config.Get<std::vector<double>>("roi_m");
    if (roi.size() != 4 || !(roi[2] > roi[0]) || !(roi[3] > roi[1])) {
      config.Fail("roi_m", "expected [x_min, y_min, x_max, y_max] with x_max > x_min and y_max > y_min");
    }
    roi_origin_ = {roi[0], roi[1]};
    const double cols = std::ceil((roi[2] - roi[0]) / texel_ - 1e-9);
    const double rows = std::ceil((roi[3] - roi[1]) / texel_ - 1e-9);
    if (cols * rows > 4.0e7) config.Fail("texel_m", "expected at most 4e7 texels over roi_m");
    map_acc_.emplace(static_cast<int>(cols), static_cast<int>(rows), floor_);
    map_scale_ = config.Get<int>("map_scale");
    colour_bar_ = config.Get<bool>("colour_bar");
    units_ = config.Get<std::string>("units");
    frame_id_ = config.Get<std::string>("frame_id");
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    finished_.clear();
    current_.reset();
    dropped_ = 0;
    have_camera_ = false;
    have_info_ = false;
    local_in_robot_ = Eigen::Isometry3d::Identity();
    local_msg_ = {};
    RebuildMap();
    left_acc_.reset();
    right_acc_.reset();
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    const bool palpations_changed = DrainEstimates();
    const bool geometry_changed = ReadGeometry();
    if (geometry_changed) RebuildImages();
    if (palpations_changed) UpdateRange();
    if (stereo_.Read() == rsoi::ReadStatus::kNew) RenderOverlays();
    if (map_dirty_) RenderMapOutputs();
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    Log(rsoi::LogLevel::kInfo, std::to_string(finished_.size()) + " palpations mapped, " + std::to_string(dropped_) +
                                   " dropped (no usable estimate before release)");
    return rsoi::CallbackReturn::kSuccess;
  }

 private:
  double ValueOf(const rsoi::msg::TissueEstimate& e) const { return use_index_ ? e.stiffness_index : e.stiffness; }

  // Palpated point as the painted estimate gives it (estimators fix it at contact unless asked to
  // report where they measured), released at loss of contact; true when a palpation finished.
  bool DrainEstimates() {
    bool finished = false;
    while (estimate_.Read() == rsoi::ReadStatus::kNew) {
      const rsoi::msg::TissueEstimate& e = estimate_.value();
      if (e.in_contact && !current_ && e.contact_location.allFinite())
        current_ = Palpation{e.contact_location, 0.0, false};
      if (e.in_contact && current_) {
        const double k = ValueOf(e);
        if (std::isfinite(k) && (!wait_converged_ || e.converged)) {
          current_->stiffness = k;
          current_->painted = true;
          // Where the estimator says it measured: the contact point unless it reports otherwise.
          if (e.contact_location.allFinite()) current_->location = e.contact_location;
        }
      }
      if (!e.in_contact && current_) {
        if (current_->painted) {
          finished_.push_back(*current_);
          AddToAccumulators(finished_.back());
          map_dirty_ = true;
        } else {
          ++dropped_;
        }
        current_.reset();
        finished = true;
      }
    }
    return finished || current_.has_value();
  }

  bool ReadGeometry() {
    bool changed = false;
    if (IsFresh(camera_to_robot_.Read())) {
      const auto& t = camera_to_robot_.value();
      if (t.translation.allFinite() && t.rotation.coeffs().allFinite() && t.rotation.norm() > 0.5 &&
          (!have_camera_ || !SameTransform(t, camera_msg_))) {
        camera_msg_ = t;
        camera_in_robot_ = t.ToIsometry();
        camera_in_robot_.linear() = t.rotation.normalized().toRotationMatrix();
        have_camera_ = true;
        changed = true;
      }
    }
    if (local_to_robot_.connected() && IsFresh(local_to_robot_.Read())) {
      const auto& t = local_to_robot_.value();
      if (t.translation.allFinite() && t.rotation.coeffs().allFinite() && t.rotation.norm() > 0.5 &&
          !SameTransform(t, local_msg_)) {
        local_msg_ = t;
        local_in_robot_ = t.ToIsometry();
        local_in_robot_.linear() = t.rotation.normalized().toRotationMatrix();
        RebuildMap();
      }
    }
    if (IsFresh(camera_info_.Read())) {
      const auto& c = camera_info_.value();
      // Rebuilt when the camera changes; a CameraInfo the model refuses is said once and ignored.
      if (!have_info_ || c.width != info_.width || c.height != info_.height || c.k != info_.k || c.d != info_.d ||
          c.r != info_.r || c.p != info_.p || c.baseline_m != info_.baseline_m) {
        std::string why = rsoi::msg::StereoCameraModel::CheckLeft(c);
        if (why.empty() && (c.width == 0 || c.height == 0)) why = "camera_info: width, height: expected > 0";
        if (why.empty()) {
          model_ = rsoi::msg::StereoCameraModel::FromLeft(c);
          info_ = c;
          have_info_ = true;
          changed = true;
        } else if (why != refused_info_) {
          refused_info_ = why;
          Log(rsoi::LogLevel::kWarn, "camera_info ignored: " + why);
        }
      }
    }
    return changed;
  }

  // The palpated point in the left camera frame, projected with P after R into the rectified
  // image (the overlay draws on rectified video; K describes the raw image).
  std::optional<sm::Splat> ImageSplat(const Palpation& p, bool right) const {
    const Eigen::Vector3d c = camera_in_robot_.inverse() * p.location;
    const Eigen::Vector3d rect = model_.left().CameraToRectified(c);
    if (!(rect.z() > 1e-9) || !rect.allFinite()) return std::nullopt;
    const Eigen::Vector2d uv = model_.ProjectCameraPoint(c, right);
    const double radius_px = model_.left().fx() * disc_radius_ / rect.z();
    return sm::Splat{uv.x(), uv.y(), sm::SigmaForRadius(radius_px), p.stiffness};
  }

  sm::Splat MapSplat(const Palpation& p) const {
    const Eigen::Vector3d l = local_in_robot_.inverse() * p.location;  // projected along local z
    return {(l.x() - roi_origin_.x()) / texel_ - 0.5, (l.y() - roi_origin_.y()) / texel_ - 0.5,
            sm::SigmaForRadius(disc_radius_ / texel_), p.stiffness};
  }

  void AddToAccumulators(const Palpation& p) {
    map_acc_->Add(MapSplat(p));
    if (left_acc_ && right_acc_) {
      if (const auto s = ImageSplat(p, false)) left_acc_->Add(*s);
      if (const auto s = ImageSplat(p, true)) right_acc_->Add(*s);
    }
  }

  void RebuildImages() {
    left_acc_.reset();
    right_acc_.reset();
    if (!have_camera_ || !have_info_) return;
    const int width = static_cast<int>(info_.width);
    const int height = static_cast<int>(info_.height);
    left_acc_.emplace(width, height, floor_);
    right_acc_.emplace(width, height, floor_);
    for (const Palpation& p : finished_) {
      if (const auto s = ImageSplat(p, false)) left_acc_->Add(*s);
      if (const auto s = ImageSplat(p, true)) right_acc_->Add(*s);
    }
  }

  void RebuildMap() {
    map_dirty_ = true;
    map_acc_->Clear();
    for (const Palpation& p : finished_) map_acc_->Add(MapSplat(p));
  }

  void UpdateRange() {
    if (!adaptive_) return;
    double lo = INFINITY;
    double hi = -INFINITY;
    for (const Palpation& p : finished_) {
      lo = std::min(lo, p.stiffness);
      hi = std::max(hi, p.stiffness);
    }
    if (current_ && current_->painted) {
      lo = std::min(lo, current_->stiffness);
      hi = std::max(hi, current_->stiffness);
    }
    if (hi > lo && (hi != style_.k_max || lo != style_.k_min)) {
      style_.k_min = lo;
      style_.k_max = hi;
      map_dirty_ = true;
    }
  }

  void RenderOne(const rsoi::msg::Image& in, bool right, rsoi::OutputPort<rsoi::msg::Image>& port) {
    if (in.empty() || in.encoding != "rgb8" || in.stride < 3 * in.width ||
        in.data->size() < static_cast<std::size_t>(in.stride) * in.height) {
      return;  // not an image this overlay can draw on: nothing is published rather than a wrong one
    }
    const cv::Mat video(static_cast<int>(in.height), static_cast<int>(in.width), CV_8UC3,
                        const_cast<std::uint8_t*>(in.data->data()), in.stride);
    cv::Mat out;
    rsoi::msg::Image msg = NewImage(in.header, video.cols, video.rows, "rgb8", 3, &out);
    std::optional<sm::Accumulator>& acc = right ? right_acc_ : left_acc_;
    if (acc && acc->width() == video.cols && acc->height() == video.rows) {
      std::optional<sm::Splat> live;
      if (current_ && current_->painted) live = ImageSplat(*current_, right);
      sm::Composite(video, *acc, live, style_, scratch_, out);
    } else {
      video.copyTo(out);  // no registration or camera model yet: the plain video
    }
    if (colour_bar_) {
      const int h = std::max(20, video.rows / 3);
      const int w = std::max(8, video.cols / 60);
      sm::DrawColourBar(out, cv::Rect(video.cols - w - 70, 12, w, h), style_, units_);
    }
    port.Write(msg);
  }

  void RenderOverlays() {
    const rsoi::msg::StereoImage& s = stereo_.value();
    RenderOne(s.left, false, overlay_left_);
    RenderOne(s.right, true, overlay_right_);
  }

  void RenderMapOutputs() {
    rsoi::msg::Header header;
    header.stamp_ns = Now();
    header.frame_id = frame_id_;
    header.seq = ++map_seq_;
    map_dirty_ = false;
    const cv::Mat rendered = sm::RenderMap(*map_acc_, style_, map_scale_, units_);
    cv::Mat view;
    rsoi::msg::Image map = NewImage(header, rendered.cols, rendered.rows, "rgb8", 3, &view);
    rendered.copyTo(view);
    map_.Write(map);
    rsoi::msg::Image values = NewImage(header, map_acc_->width(), map_acc_->height(), "32FC2", 8, &view);
    for (int y = 0; y < map_acc_->height(); ++y) {
      auto* row = view.ptr<cv::Vec2f>(y);
      for (int x = 0; x < map_acc_->width(); ++x) {
        const float h = map_acc_->sum_h(x, y);
        row[x] = cv::Vec2f(h > 0.0f ? map_acc_->sum_hk(x, y) / h : 0.0f, h);
      }
    }
    map_values_.Write(values);
    if (map_interpolated_.connected()) {
      // The same palpations, interpolated so that each reads its own value at its point and the
      // map varies linearly between them (the display's blend mixes every palpation with its
      // neighbours over the disc, which flattens a lump no palpation hits centrally).
      std::vector<sm::Sample> samples;
      samples.reserve(finished_.size());
      for (const Palpation& p : finished_) {
        const sm::Splat s = MapSplat(p);
        samples.push_back({s.x, s.y, s.stiffness});
      }
      const cv::Mat linear = sm::InterpolateLinear(samples, map_acc_->width(), map_acc_->height());
      rsoi::msg::Image interpolated = NewImage(header, linear.cols, linear.rows, "32FC2", 8, &view);
      linear.copyTo(view);
      map_interpolated_.Write(interpolated);
    }
  }

  rsoi::InputPort<rsoi::msg::TissueEstimate>& estimate_;
  rsoi::InputPort<rsoi::msg::StereoImage>& stereo_;
  rsoi::InputPort<rsoi::msg::CameraInfo>& camera_info_;
  rsoi::InputPort<rsoi::msg::Transform>& camera_to_robot_;
  rsoi::InputPort<rsoi::msg::Transform>& local_to_robot_;
  rsoi::OutputPort<rsoi::msg::Image>& overlay_left_;
  rsoi::OutputPort<rsoi::msg::Image>& overlay_right_;
  rsoi::OutputPort<rsoi::msg::Image>& map_;
  rsoi::OutputPort<rsoi::msg::Image>& map_values_;
  rsoi::OutputPort<rsoi::msg::Image>& map_interpolated_;

  sm::Style style_;
  bool adaptive_ = false;
  bool use_index_ = false;
  bool wait_converged_ = false;
  double disc_radius_ = 0.005;
  double floor_ = 1e-3;
  double texel_ = 0.0005;
  Eigen::Vector2d roi_origin_ = Eigen::Vector2d::Zero();
  int map_scale_ = 2;
  bool colour_bar_ = true;
  std::string units_;
  std::string frame_id_;

  std::vector<Palpation> finished_;
  std::optional<Palpation> current_;
  std::uint64_t dropped_ = 0;
  std::uint64_t map_seq_ = 0;
  bool map_dirty_ = true;  // the map outputs are published when they change (and at the first step)
  bool have_camera_ = false;
  bool have_info_ = false;
  rsoi::msg::Transform camera_msg_;
  rsoi::msg::Transform local_msg_;
  Eigen::Isometry3d camera_in_robot_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d local_in_robot_ = Eigen::Isometry3d::Identity();
  rsoi::msg::StereoCameraModel model_;
  rsoi::msg::CameraInfo info_;  // what model_ was built from
  std::string refused_info_;    // the last refusal logged
  std::optional<sm::Accumulator> left_acc_;
  std::optional<sm::Accumulator> right_acc_;
  std::optional<sm::Accumulator> map_acc_;
  sm::Scratch scratch_;
};

}  // namespace

RSOI_PLUGIN(StiffnessMapOverlay, "stiffness_map", "1.0.0")
