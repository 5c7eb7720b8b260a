// fixture_metrics: evaluates a forbidden-region virtual fixture against the phantom's truth and
// plots the tip trajectory with force arrows (Fig. 4.15). See README.md.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <unordered_set>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <rsoi/rsoi.hpp>

#include "rsoi/phantom/phantom.hpp"

namespace {

// Cells of the forbidden region's footprint (robot xy), shrunk by one cell so that the region's
// ragged border does not count.
class Footprint {
 public:
  Footprint() = default;
  Footprint(const rsoi::msg::PointCloudData& cloud, double cell) : cell_(cell) {
    std::unordered_set<std::int64_t> raw;
    for (const auto& p : cloud.xyz) {
      if (p.allFinite()) raw.insert(Key(Cell(p.x()), Cell(p.y())));
    }
    for (const auto k : raw) {
      const auto cx = static_cast<std::int32_t>(k >> 32), cy = static_cast<std::int32_t>(k & 0xffffffff);
      bool all = true;
      for (int dx = -1; dx <= 1 && all; ++dx) {
        for (int dy = -1; dy <= 1 && all; ++dy) all = raw.count(Key(cx + dx, cy + dy)) > 0;
      }
      if (all) cells_.insert(k);
    }
  }
  bool Contains(double x, double y) const { return cells_.count(Key(Cell(x), Cell(y))) > 0; }
  bool empty() const { return cells_.empty(); }

 private:
  std::int32_t Cell(double v) const { return static_cast<std::int32_t>(std::floor(v / cell_)); }
  static std::int64_t Key(std::int32_t x, std::int32_t y) {
    return (static_cast<std::int64_t>(x) << 32) | static_cast<std::int64_t>(static_cast<std::uint32_t>(y));
  }
  double cell_ = 0.002;
  std::unordered_set<std::int64_t> cells_;
};

struct Sample {
  double t;
  Eigen::Vector3d tool;
  Eigen::Vector3d force;
  Eigen::Vector3d fixture_force;
  bool inside;
};

class FixtureMetrics final : public rsoi::Component {
 public:
  FixtureMetrics()
      : tool_cp_(DeclareInput<rsoi::msg::Pose>("tool_cp", {.units = "m", .doc = "Slave tool tip, robot frame."})),
        region_(DeclareInput<rsoi::msg::PointCloud>(
            "region", {.units = "m", .doc = "Forbidden-region cloud.", .required = false})),
        surface_(DeclareInput<rsoi::msg::PointCloud>(
            "surface", {.units = "m", .doc = "Fixture points and normals.", .required = false})),
        force_(
            DeclareInput<rsoi::msg::Wrench>("force", {.units = "N", .doc = "Measured tool force.", .required = false})),
        fixture_force_(DeclareInput<rsoi::msg::Wrench>("fixture_force",
                                                       {.units = "N", .doc = "Fixture force.", .required = false})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    const std::string file = config.Get<std::string>("phantom");
    const std::string path = FindDataFile(file);
    if (path.empty())
      config.Fail("phantom", "expected a phantom file on the data path, got \"" + file + "\" (not found)");
    phantom_.emplace(rsoi::phantom::Phantom::Load(path));
    origin_ = config.Get<Eigen::Vector3d>("phantom_origin_m");
    offset_ = config.Get<double>("offset_m");
    cell_ = config.Get<double>("footprint_cell_m");
    metrics_file_ = config.Get<std::string>("metrics_file");
    plot_file_ = config.Get<std::string>("plot_file");
    arrow_period_ = config.Get<double>("arrow_period_s");
    arrow_scale_ = config.Get<double>("arrow_m_per_n");
    label_ = config.Get<std::string>("label");
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    samples_.clear();
    samples_.reserve(1 << 14);
    keep_period_ = 0.01;
    next_keep_ = 0.0;
    footprint_ = Footprint();
    region_points_ = 0;
    surface_msg_.reset();
    wall_pen_ = tissue_pen_ = -std::numeric_limits<double>::infinity();
    ticks_inside_ = ticks_beyond_ = 0;
    fixture_seen_ = false;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    if (region_.Read() == rsoi::ReadStatus::kNew && region_.value().data) {
      footprint_ = Footprint(*region_.value().data, cell_);
      region_points_ = region_.value().size();
    }
    if (surface_.Read() == rsoi::ReadStatus::kNew && surface_.value().data) surface_msg_ = surface_.value().data;
    const bool f_ok = rsoi::IsFresh(force_.Read());
    const bool ff_ok = rsoi::IsFresh(fixture_force_.Read());
    fixture_seen_ = fixture_seen_ || ff_ok;
    if (!rsoi::IsFresh(tool_cp_.Read()) || !tool_cp_.value().position.allFinite()) return rsoi::StepResult::kOk;
    const Eigen::Vector3d x = tool_cp_.value().position;
    const Eigen::Vector3d local = x - origin_;
    const double surface_z = phantom_->Height(local.x(), local.y()) + origin_.z();
    const bool inside = !footprint_.empty() && footprint_.Contains(x.x(), x.y());
    if (inside) {
      ++ticks_inside_;
      const double below_wall = surface_z + offset_ - x.z();
      wall_pen_ = std::max(wall_pen_, below_wall);
      tissue_pen_ = std::max(tissue_pen_, surface_z - x.z());
      if (below_wall > 0.0) ++ticks_beyond_;
    }
    // The plot's samples: one per keep_period_ (10 ms, the plot's resolution), at most kMaxSamples
    // (then every other one goes and the period doubles), so an hour-long run holds a bounded
    // trajectory (every tick of one held 350 MB).
    const double t = rsoi::ToSeconds(Now());
    if (t + 1e-9 >= next_keep_) {
      next_keep_ = t + keep_period_;
      samples_.push_back({t, x, f_ok ? force_.value().force : Eigen::Vector3d::Zero(),
                          ff_ok ? fixture_force_.value().force : Eigen::Vector3d::Zero(), inside});
      if (samples_.size() >= kMaxSamples) {
        for (std::size_t i = 0; 2 * i < samples_.size(); ++i) samples_[i] = samples_[2 * i];
        samples_.resize((samples_.size() + 1) / 2);
        keep_period_ *= 2.0;
      }
    }
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    nlohmann::json m;
    m["label"] = label_;
    m["offset_m"] = offset_;
    m["region_points"] = region_points_;
    m["ticks_inside_region"] = ticks_inside_;
    m["ticks_beyond_wall"] = ticks_beyond_;
    m["fixture_active"] = fixture_seen_;
    const bool measured = ticks_inside_ > 0;
    m["penetration_max_m"] = measured ? nlohmann::json(std::max(0.0, wall_pen_)) : nlohmann::json(nullptr);
    m["wall_clearance_min_m"] = measured ? nlohmann::json(-wall_pen_) : nlohmann::json(nullptr);
    m["tissue_penetration_max_m"] = measured ? nlohmann::json(std::max(0.0, tissue_pen_)) : nlohmann::json(nullptr);
    if (surface_msg_ && surface_msg_->normals.size() == surface_msg_->size() && surface_msg_->size() > 0) {
      double sum = 0.0, worst = 0.0, height_sum = 0.0, below = 0.0;
      for (std::size_t i = 0; i < surface_msg_->size(); ++i) {
        const Eigen::Vector3d p = surface_msg_->xyz[i].cast<double>() - origin_;
        const double dz = p.z() - phantom_->Height(p.x(), p.y());
        height_sum += std::abs(dz);
        below = std::max(below, -dz);
        const Eigen::Vector3d n = surface_msg_->normals[i].cast<double>().normalized();
        const double e = std::acos(std::clamp(n.dot(phantom_->Normal(p.x(), p.y())), -1.0, 1.0)) * 180.0 / M_PI;
        sum += e;
        worst = std::max(worst, e);
      }
      m["cloud_points"] = surface_msg_->size();
      m["normal_error_deg_mean"] = sum / static_cast<double>(surface_msg_->size());
      m["normal_error_deg_max"] = worst;
      m["surface_height_error_mean_m"] = height_sum / static_cast<double>(surface_msg_->size());
      m["surface_below_truth_max_m"] = below;
    } else {
      m["cloud_points"] = region_points_;  // no fixture ran: the cloud is the region's
      m["normal_error_deg_mean"] = nullptr;
      m["normal_error_deg_max"] = nullptr;
    }
    std::ofstream(OutputPath(metrics_file_)) << m.dump(2) << "\n";
    if (!plot_file_.empty()) Plot(m);
    Log(rsoi::LogLevel::kInfo, "metrics: " + m.dump());
    return rsoi::CallbackReturn::kSuccess;
  }

 private:
  // Side view (robot x-z) at the trajectory's median y: true surface, wall over the region, the
  // tip every 10 ms (every kept sample; blue), measured force (red) and fixture force (green) arrows.
  void Plot(const nlohmann::json& m) const {
    if (samples_.empty()) return;
    std::vector<double> ys;
    for (const auto& s : samples_) ys.push_back(s.tool.y());
    std::nth_element(ys.begin(), ys.begin() + static_cast<long>(ys.size() / 2), ys.end());
    const double y = ys[ys.size() / 2];
    double x0 = 1e9, x1 = -1e9, z0 = 1e9, z1 = -1e9;
    for (const auto& s : samples_) {
      x0 = std::min(x0, s.tool.x());
      x1 = std::max(x1, s.tool.x());
      z0 = std::min(z0, s.tool.z());
      z1 = std::max(z1, s.tool.z());
    }
    x0 -= 0.01;
    x1 += 0.01;
    z0 = std::min(z0, origin_.z() + phantom_->Height(x0 - origin_.x(), y - origin_.y())) - 0.01;
    z1 += 0.01;
    const int w = 1200, h = std::clamp(static_cast<int>(w * (z1 - z0) / (x1 - x0)), 300, 900);
    const double sx = w / (x1 - x0), sz = h / (z1 - z0);
    const auto px = [&](double x, double z) {
      return cv::Point(static_cast<int>((x - x0) * sx), static_cast<int>((z1 - z) * sz));
    };
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::Point prev;
    for (int i = 0; i <= 400; ++i) {
      const double x = x0 + (x1 - x0) * i / 400.0;
      const double zs = origin_.z() + phantom_->Height(x - origin_.x(), y - origin_.y());
      const cv::Point p = px(x, zs);
      if (i > 0) cv::line(img, prev, p, cv::Scalar(60, 60, 60), 2, cv::LINE_AA);
      if (footprint_.Contains(x, y)) cv::circle(img, px(x, zs + offset_), 1, cv::Scalar(0, 160, 255), -1);
      prev = p;
    }
    double next_arrow = 0.0;
    for (const auto& s : samples_) {
      cv::circle(img, px(s.tool.x(), s.tool.z()), 2, s.inside ? cv::Scalar(200, 0, 0) : cv::Scalar(220, 160, 120), -1);
      if (s.t + 1e-9 >= next_arrow) {
        next_arrow = s.t + arrow_period_;
        const auto arrow = [&](const Eigen::Vector3d& f, const cv::Scalar& c) {
          if (f.norm() < 0.02) return;
          const Eigen::Vector3d e = s.tool + arrow_scale_ * f;
          cv::arrowedLine(img, px(s.tool.x(), s.tool.z()), px(e.x(), e.z()), c, 1, cv::LINE_AA, 0, 0.2);
        };
        arrow(s.force, cv::Scalar(0, 0, 220));
        arrow(s.fixture_force, cv::Scalar(0, 170, 0));
      }
    }
    const auto text = [&](const std::string& t, int row) {
      cv::putText(img, t, cv::Point(10, 22 * row), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    };
    text(std::string(fixture_seen_ ? "with FRVF" : "without FRVF") + (label_.empty() ? "" : " (" + label_ + ")") +
             ", side view at y = " + std::to_string(y).substr(0, 6) + " m; grey: true surface, orange: wall",
         1);
    text("blue: slave tip (dark: inside the region), red: measured force, green: fixture force (" +
             std::to_string(arrow_scale_ * 1000).substr(0, 4) + " mm/N)",
         2);
    const auto num = [](const nlohmann::json& v) {
      return v.is_null() ? std::string("n/a") : std::to_string(v.get<double>() * 1000).substr(0, 5) + " mm";
    };
    text("penetration below the wall (max): " + num(m["penetration_max_m"]) +
             ", into the tissue: " + num(m["tissue_penetration_max_m"]),
         3);
    cv::imwrite(OutputPath(plot_file_), img);
  }

  rsoi::InputPort<rsoi::msg::Pose>& tool_cp_;
  rsoi::InputPort<rsoi::msg::PointCloud>& region_;
  rsoi::InputPort<rsoi::msg::PointCloud>& surface_;
  rsoi::InputPort<rsoi::msg::Wrench>& force_;
  rsoi::InputPort<rsoi::msg::Wrench>& fixture_force_;
  std::optional<rsoi::phantom::Phantom> phantom_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double offset_ = 0.01, cell_ = 0.002, arrow_period_ = 0.1, arrow_scale_ = 0.01;
  std::string metrics_file_, plot_file_, label_;
  static constexpr std::size_t kMaxSamples = 1 << 15;  // 5.5 min at 100 Hz; 3 MB
  std::vector<Sample> samples_;
  double keep_period_ = 0.01;
  double next_keep_ = 0.0;
  Footprint footprint_;
  std::size_t region_points_ = 0;
  std::shared_ptr<const rsoi::msg::PointCloudData> surface_msg_;
  double wall_pen_ = 0.0, tissue_pen_ = 0.0;
  std::uint64_t ticks_inside_ = 0, ticks_beyond_ = 0;
  bool fixture_seen_ = false;
};

}  // namespace

RSOI_PLUGIN(FixtureMetrics, "fixture_metrics", "1.0.0")
