// sink/lump_evaluation: how well the stiffness map finds the phantom's lump (Yamamoto 2011,
// 2.6.3): TPR, PPV and the centroid error over a sweep of stiffness thresholds. See README.md.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <rsoi/phantom/phantom.hpp>
#include <rsoi/rsoi.hpp>

#include "palpation_scores.hpp"

namespace {

struct Row {
  double threshold = 0.0;
  double tpr = 0.0;
  double ppv = 0.0;
  std::optional<double> centroid_error;
  std::optional<Eigen::Vector2d> centroid;
  std::size_t detected = 0;
};

// One map segmented over the threshold sweep, at its best threshold (with the truth), at the
// fixed threshold and at the map's own half maximum (both without).
struct Segmentation {
  std::vector<Row> rows;
  std::size_t best = 0;
  std::optional<Row> fixed;
  std::optional<Row> half_maximum;
};

std::string Num(const std::optional<double>& v) {
  if (!v) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", *v);
  return b;
}

class LumpEvaluation final : public rsoi::Component {
 public:
  LumpEvaluation()
      : map_values_(DeclareInput<rsoi::msg::Image>(
            "map_values",
            {.units = "N/m^n, 1", .doc = "The stiffness map's texels (stiffness_map.map_values, 32FC2)."})),
        map_interpolated_(DeclareInput<rsoi::msg::Image>(
            "map_interpolated", {.units = "N/m^n, 1",
                                 .doc = "The palpations interpolated linearly (stiffness_map.map_interpolated, 32FC2).",
                                 .required = false})),
        local_to_robot_(DeclareInput<rsoi::msg::Transform>(
            "local_to_robot",
            {.units = "m", .doc = "Pose of the map's local frame in the robot frame.", .required = false})),
        estimate_(DeclareInput<rsoi::msg::TissueEstimate>(
            "estimate", {.units = "", .doc = "Tissue estimates (a queue), to count palpations.", .required = false})),
        tool_pose_(DeclareInput<rsoi::msg::Pose>(
            "tool_pose", {.units = "m",
                          .doc = "The tool tip (a queue), to score each estimate where it was made.",
                          .required = false})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    const std::string name = config.Get<std::string>("phantom");
    try {
      phantom_.emplace(rsoi::phantom::Phantom::Load(FindDataFile(name)));
    } catch (const std::runtime_error& e) {
      config.Fail("phantom", std::string("cannot load the phantom: ") + e.what());
    }
    origin_ = config.Get<Eigen::Vector3d>("phantom_origin_m");
    sample_depth_ = config.Get<double>("sample_depth_m", phantom_->lump_depth());
    level_ = config.Get<double>("lump_fraction_level");
    coverage_ = config.Get<double>("min_coverage");
    const std::string segmentation = config.Get<std::string>("segmentation");
    if (segmentation == "interpolated" && !map_interpolated_.connected()) {
      config.Fail("segmentation",
                  "\"interpolated\" segments the map_interpolated input, which is not connected (connect "
                  "stiffness_map.map_interpolated, or choose \"blend\")");
    }
    interpolated_ = segmentation == "interpolated" || (segmentation == "auto" && map_interpolated_.connected());
    const std::vector<double> roi = config.Get<std::vector<double>>("roi_m");
    if (roi.size() != 4 || !(roi[2] > roi[0]) || !(roi[3] > roi[1])) {
      config.Fail("roi_m", "expected [x_min, y_min, x_max, y_max] with x_max > x_min and y_max > y_min");
    }
    roi_ = {roi[0], roi[1]};
    texel_ = config.Get<double>("texel_m");
    cols_ = static_cast<int>(std::ceil((roi[2] - roi[0]) / texel_ - 1e-9));
    rows_ = static_cast<int>(std::ceil((roi[3] - roi[1]) / texel_ - 1e-9));
    const std::vector<double> sweep = config.Get<std::vector<double>>("thresholds");
    if (sweep.size() != 3 || !(sweep[1] > sweep[0]) || !(sweep[2] >= 2)) {
      config.Fail("thresholds", "expected [first, last, count] with last > first and count >= 2");
    }
    sweep_ = sweep;
    roc_file_ = config.Get<std::string>("roc_file");
    plot_file_ = config.Get<std::string>("plot_file");
    metrics_file_ = config.Get<std::string>("metrics_file");
    units_ = config.Get<std::string>("units");
    fixed_threshold_ =
        config.Has("fixed_threshold") ? std::optional<double>(config.Get<double>("fixed_threshold")) : std::nullopt;
    palpations_file_ = config.Get<std::string>("palpations_file");
    convergence_plot_file_ = config.Get<std::string>("convergence_plot_file");
    const double x_c = config.Get<double>("stiffness_index_depth_m");
    const double tolerance = config.Get<double>("settle_tolerance");
    scores_.Configure(&*phantom_, origin_, sample_depth_, x_c, tolerance, level_);
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    last_.reset();
    last_interpolated_.reset();
    palpations_ = 0;
    in_contact_ = false;
    scores_.Reset();
    tool_.clear();
    tool_.reserve(1024);
    local_ = Eigen::Isometry3d::Identity();
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    if (map_values_.Read() == rsoi::ReadStatus::kNew) last_ = map_values_.value();
    if (map_interpolated_.connected() && map_interpolated_.Read() == rsoi::ReadStatus::kNew) {
      last_interpolated_ = map_interpolated_.value();
    }
    if (local_to_robot_.connected() && IsFresh(local_to_robot_.Read())) {
      const auto& t = local_to_robot_.value();
      if (t.translation.allFinite() && t.rotation.coeffs().allFinite() && t.rotation.norm() > 0.5) {
        local_ = t.ToIsometry();
        local_.linear() = t.rotation.normalized().toRotationMatrix();
      }
    }
    if (tool_pose_.connected()) {
      while (tool_pose_.Read() == rsoi::ReadStatus::kNew) {
        tool_.push_back({tool_pose_.value().header.stamp_ns, tool_pose_.value().position});
      }
    }
    if (estimate_.connected()) {
      while (estimate_.Read() == rsoi::ReadStatus::kNew) {
        const rsoi::msg::TissueEstimate& e = estimate_.value();
        const bool c = e.in_contact;
        if (c && !in_contact_) ++palpations_;
        scores_.Add(e, ToolAt(e.header.stamp_ns));
        in_contact_ = c;
      }
    }
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    if (!last_ || last_->empty()) {
      Log(rsoi::LogLevel::kWarn, "no stiffness map received: nothing evaluated");
      return rsoi::CallbackReturn::kSuccess;
    }
    // Said loudly, but not thrown: deactivation must complete for the rest of the deployment.
    if (!Fits(*last_, "map_values")) return rsoi::CallbackReturn::kSuccess;
    const rsoi::msg::Image* interpolated = nullptr;
    if (last_interpolated_ && !last_interpolated_->empty()) {
      if (!Fits(*last_interpolated_, "map_interpolated")) return rsoi::CallbackReturn::kSuccess;
      interpolated = &*last_interpolated_;
    } else if (interpolated_) {
      Log(rsoi::LogLevel::kWarn, "no map_interpolated received: the blended map is segmented");
    }
    Evaluate(*last_, interpolated);
    return rsoi::CallbackReturn::kSuccess;
  }

 private:
  // The tool tip at `stamp`: the last pose stamped at or before it (poses older than that one
  // are dropped, estimates arrive in order); none when unconnected or not yet received.
  std::optional<Eigen::Vector3d> ToolAt(rsoi::TimeNs stamp) {
    std::size_t i = 0;
    while (i + 1 < tool_.size() && tool_[i + 1].first <= stamp) ++i;
    tool_.erase(tool_.begin(), tool_.begin() + static_cast<std::ptrdiff_t>(i));
    if (tool_.empty() || tool_.front().first > stamp) return std::nullopt;
    return tool_.front().second;
  }

  bool Fits(const rsoi::msg::Image& m, const std::string& port) {
    if (m.encoding == "32FC2" && static_cast<int>(m.width) == cols_ && static_cast<int>(m.height) == rows_ &&
        m.stride >= 8 * m.width && m.data->size() >= static_cast<std::size_t>(m.stride) * m.height) {
      return true;
    }
    Log(rsoi::LogLevel::kError, port + " is " + std::to_string(m.width) + "x" + std::to_string(m.height) + " " +
                                    m.encoding + ", expected " + std::to_string(cols_) + "x" + std::to_string(rows_) +
                                    " 32FC2 (roi_m and texel_m must match the stiffness map's): nothing evaluated");
    return false;
  }

  // Phantom-frame (x, y) of texel (c, r): its centre in the local x-y plane, through the robot frame.
  Eigen::Vector2d TexelInPhantom(int c, int r) const {
    const Eigen::Vector3d local(roi_.x() + (c + 0.5) * texel_, roi_.y() + (r + 0.5) * texel_, 0.0);
    return (local_ * local - origin_).head<2>();
  }

  // Each texel's value where it can be detected, -inf where not: the blend where its summed
  // saturation reaches min_coverage (it was palpated), the interpolant inside its triangulation.
  std::vector<float> Detectable(const rsoi::msg::Image& m, bool interpolated) const {
    const cv::Mat values(rows_, cols_, CV_32FC2, const_cast<std::uint8_t*>(m.data->data()), m.stride);
    std::vector<float> out;
    out.reserve(static_cast<std::size_t>(rows_) * static_cast<std::size_t>(cols_));
    for (int r = 0; r < rows_; ++r) {
      for (int c = 0; c < cols_; ++c) {
        const cv::Vec2f v = values.at<cv::Vec2f>(r, c);
        const bool covered = interpolated ? v[1] > 0.0f : v[1] >= coverage_;
        out.push_back(covered ? v[0] : -INFINITY);
      }
    }
    return out;
  }

  void Evaluate(const rsoi::msg::Image& blend_map, const rsoi::msg::Image* interpolated_map) {
    std::vector<Eigen::Vector2d> where;
    std::vector<char> lump;
    std::size_t lump_count = 0;
    for (int r = 0; r < rows_; ++r) {
      for (int c = 0; c < cols_; ++c) {
        const Eigen::Vector2d p = TexelInPhantom(c, r);
        const bool is_lump = phantom_->LumpFraction(p.x(), p.y(), sample_depth_) >= level_;
        lump_count += is_lump ? 1 : 0;
        where.push_back(p);
        lump.push_back(is_lump ? 1 : 0);
      }
    }
    const Eigen::Vector2d centre = phantom_->lump_center();
    auto segment = [&](const std::vector<float>& stiffness) {
      auto row_at = [&](double threshold) {
        Row row;
        row.threshold = threshold;
        std::size_t a = 0;
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        for (std::size_t t = 0; t < stiffness.size(); ++t) {
          if (!(stiffness[t] >= row.threshold)) continue;
          ++row.detected;
          a += static_cast<std::size_t>(lump[t]);
          sum += where[t];
        }
        row.tpr = lump_count > 0 ? static_cast<double>(a) / static_cast<double>(lump_count) : 0.0;
        row.ppv = row.detected > 0 ? static_cast<double>(a) / static_cast<double>(row.detected) : 0.0;
        if (row.detected > 0) {
          row.centroid = sum / static_cast<double>(row.detected);
          row.centroid_error = (*row.centroid - centre).norm();
        }
        return row;
      };
      Segmentation s;
      const int n = static_cast<int>(sweep_[2]);
      for (int i = 0; i < n; ++i) s.rows.push_back(row_at(sweep_[0] + (sweep_[1] - sweep_[0]) * i / (n - 1)));
      for (std::size_t i = 1; i < s.rows.size(); ++i) {
        if (s.rows[i].tpr + s.rows[i].ppv > s.rows[s.best].tpr + s.rows[s.best].ppv) s.best = i;
      }
      if (fixed_threshold_) s.fixed = row_at(*fixed_threshold_);
      if (const std::optional<double> half = HalfMaximum(stiffness)) s.half_maximum = row_at(*half);
      return s;
    };
    const Segmentation blend = segment(Detectable(blend_map, false));
    const std::optional<Segmentation> interpolated =
        interpolated_map ? std::optional<Segmentation>(segment(Detectable(*interpolated_map, true))) : std::nullopt;
    const bool use_interpolated = interpolated_ && interpolated;
    const Segmentation& chosen = use_interpolated ? *interpolated : blend;
    const Row& best = chosen.rows[chosen.best];
    WriteCsv(chosen.rows);
    WritePlot(chosen.rows, chosen.best);
    scores_.WriteCsv(OutputPath(palpations_file_));
    scores_.WritePlot(OutputPath(convergence_plot_file_));
    WriteMetrics(use_interpolated ? "interpolated" : "blend", chosen, blend, interpolated, lump_count, centre);
    const std::string what = use_interpolated ? "interpolated map" : "blended map";
    Log(rsoi::LogLevel::kInfo, what + ": best threshold " + Num(best.threshold) + ": TPR " + Num(best.tpr) + ", PPV " +
                                   Num(best.ppv) + ", centroid error " + Num(best.centroid_error) + " m over " +
                                   std::to_string(palpations_) + " palpations");
    if (chosen.half_maximum) {
      const Row& h = *chosen.half_maximum;
      Log(rsoi::LogLevel::kInfo, what + ": half maximum " + Num(h.threshold) + ": TPR " + Num(h.tpr) + ", PPV " +
                                     Num(h.ppv) + ", centroid error " + Num(h.centroid_error) + " m");
    }
    if (chosen.fixed) {
      const Row& f = *chosen.fixed;
      Log(rsoi::LogLevel::kInfo, what + ": fixed threshold " + Num(f.threshold) + ": TPR " + Num(f.tpr) + ", PPV " +
                                     Num(f.ppv) + ", centroid error " + Num(f.centroid_error) + " m");
    }
  }

  // The map's own half maximum: half-way between its background — the median of the covered
  // texels, soft tissue where the lump is small against the palpated area — and its peak (the
  // highest covered texel). Chosen without the truth, like a fixed threshold, but from the contrast
  // the map shows rather than the colour range: the map blends each palpation with its neighbours,
  // so a lump reads lower than its true stiffness, the less so the more palpations fall inside it.
  static std::optional<double> HalfMaximum(std::vector<float> values) {
    values.erase(std::remove_if(values.begin(), values.end(), [](float v) { return !std::isfinite(v); }), values.end());
    if (values.size() < 2) return std::nullopt;
    const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), middle, values.end());
    const double background = *middle;
    const double peak = *std::max_element(values.begin(), values.end());
    return 0.5 * (background + peak);
  }

  std::FILE* Open(const std::string& name, std::string* path) const {
    *path = OutputPath(name);
    std::FILE* f = std::fopen(path->c_str(), "w");
    if (f == nullptr) throw std::runtime_error("cannot write " + *path + ": " + std::strerror(errno));
    return f;
  }

  void WriteCsv(const std::vector<Row>& rows) const {
    std::string path;
    std::FILE* f = Open(roc_file_, &path);
    std::fprintf(f, "threshold,tpr,ppv,centroid_error_m,detected_texels\n");
    for (const Row& r : rows) {
      std::fprintf(f, "%.9g,%.9g,%.9g,%s,%zu\n", r.threshold, r.tpr, r.ppv,
                   r.centroid_error ? Num(r.centroid_error).c_str() : "nan", r.detected);
    }
    std::fclose(f);
  }

  static std::string RowJson(const Row& r) {
    return "{\"threshold\": " + Num(r.threshold) + ", \"tpr\": " + Num(r.tpr) + ", \"ppv\": " + Num(r.ppv) +
           ", \"centroid_error_m\": " + Num(r.centroid_error) + ", \"detected_texels\": " + std::to_string(r.detected) +
           "}";
  }

  static std::string SpreadJson(const rsoi::lump_evaluation::Spread& soft, const rsoi::lump_evaluation::Spread& lump) {
    return "{\"soft_median\": " + Num(Finite(soft.median)) + ", \"soft_max\": " + Num(Finite(soft.max)) +
           ", \"lump_median\": " + Num(Finite(lump.median)) + ", \"lump_max\": " + Num(Finite(lump.max)) + "}";
  }

  static std::optional<double> Finite(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

  // The scores of every mapped palpation against the truth at its point (palpation_scores.hpp).
  std::string PalpationJson() const {
    using rsoi::lump_evaluation::Spread;
    std::size_t soft_unsettled = 0;
    std::size_t lump_unsettled = 0;
    const Spread soft_k = scores_.Settled(false, false, &soft_unsettled);
    const Spread lump_k = scores_.Settled(true, false, &lump_unsettled);
    std::size_t ignored = 0;
    const Spread soft_index = scores_.Settled(false, true, &ignored);
    const Spread lump_index = scores_.Settled(true, true, &ignored);
    return "  \"stiffness_index_error\": " + SpreadJson(scores_.IndexError(false), scores_.IndexError(true)) +
           ",\n  \"stiffness_error\": " + SpreadJson(scores_.StiffnessError(false), scores_.StiffnessError(true)) +
           ",\n  \"stiffness_index_error_at_contact\": " +
           SpreadJson(scores_.IndexError(false, true), scores_.IndexError(true, true)) +
           ",\n  \"stiffness_error_at_contact\": " +
           SpreadJson(scores_.StiffnessError(false, true), scores_.StiffnessError(true, true)) +
           ",\n  \"settle_tolerance\": " + Num(scores_.tolerance()) +
           ",\n  \"stiffness_settled_s\": " + SpreadJson(soft_k, lump_k) +
           ",\n  \"stiffness_index_settled_s\": " + SpreadJson(soft_index, lump_index) +
           ",\n  \"mapped_palpations\": {\"soft\": " + std::to_string(soft_k.count) +
           ", \"lump\": " + std::to_string(lump_k.count) + ", \"soft_unsettled\": " + std::to_string(soft_unsettled) +
           ", \"lump_unsettled\": " + std::to_string(lump_unsettled) + "}";
  }

  static std::string RowJson(const std::optional<Row>& r) { return r ? RowJson(*r) : "null"; }

  static std::string SegmentationJson(const Segmentation& s) {
    return "{\"best\": " + RowJson(s.rows[s.best]) + ", \"fixed\": " + RowJson(s.fixed) +
           ", \"half_maximum\": " + RowJson(s.half_maximum) + "}";
  }

  void WriteMetrics(const char* name, const Segmentation& chosen, const Segmentation& blend,
                    const std::optional<Segmentation>& interpolated, std::size_t lump_texels,
                    const Eigen::Vector2d& centre) const {
    const Row& best = chosen.rows[chosen.best];
    std::string path;
    std::FILE* f = Open(metrics_file_, &path);
    std::fprintf(
        f,
        "{\n  \"tpr\": %.9g,\n  \"ppv\": %.9g,\n  \"centroid_error_m\": %s,\n  \"threshold\": %.9g,\n"
        "  \"palpations\": %llu,\n  \"lump_texels\": %zu,\n  \"detected_texels\": %zu,\n"
        "  \"texel_m\": %.9g,\n  \"lump_center_m\": [%.9g, %.9g],\n  \"detected_centroid_m\": %s,\n"
        "  \"segmentation\": \"%s\",\n  \"best\": %s,\n  \"fixed\": %s,\n  \"half_maximum\": %s,\n"
        "  \"blend\": %s,\n  \"interpolated\": %s,\n%s\n}\n",
        best.tpr, best.ppv, Num(best.centroid_error).c_str(), best.threshold,
        static_cast<unsigned long long>(palpations_), lump_texels, best.detected, texel_, centre.x(), centre.y(),
        best.centroid ? ("[" + Num(best.centroid->x()) + ", " + Num(best.centroid->y()) + "]").c_str() : "null", name,
        RowJson(best).c_str(), RowJson(chosen.fixed).c_str(), RowJson(chosen.half_maximum).c_str(),
        SegmentationJson(blend).c_str(), interpolated ? SegmentationJson(*interpolated).c_str() : "null",
        PalpationJson().c_str());
    std::fclose(f);
  }

  void WritePlot(const std::vector<Row>& rows, std::size_t best) const {
    const int w = 760;
    const int h = 460;
    const int l = 70;
    const int r = 80;
    const int t = 40;
    const int b = 60;
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    const double x0 = rows.front().threshold;
    const double x1 = rows.back().threshold;
    const double e_max = 0.02;  // right axis: centroid error, 0..20 mm
    auto X = [&](double v) { return static_cast<int>(std::lround(l + (v - x0) / (x1 - x0) * (w - l - r))); };
    auto Y = [&](double v) { return static_cast<int>(std::lround(h - b - std::clamp(v, 0.0, 1.0) * (h - t - b))); };
    const cv::Scalar ink(30, 30, 30);
    const cv::Scalar grid(225, 225, 225);
    for (int i = 0; i <= 10; ++i) cv::line(img, {l, Y(i / 10.0)}, {w - r, Y(i / 10.0)}, grid, 1);
    cv::rectangle(img, cv::Point(l, t), cv::Point(w - r, h - b), ink, 1);
    auto text = [&](const std::string& s, cv::Point p, double scale = 0.45) {
      cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, ink, 1, cv::LINE_AA);
    };
    for (int i = 0; i <= 5; ++i) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.1f", i / 5.0);
      text(buf, {l - 34, Y(i / 5.0) + 5});
      std::snprintf(buf, sizeof buf, "%.0f", e_max * 1000.0 * i / 5.0);
      text(buf, {w - r + 8, Y(i / 5.0) + 5});
      const double xv = x0 + (x1 - x0) * i / 5.0;
      std::snprintf(buf, sizeof buf, "%.4g", xv);
      text(buf, {X(xv) - 18, h - b + 20});
    }
    text("stiffness threshold (" + units_ + ")", {l + 180, h - 18}, 0.5);
    text("TPR, PPV", {8, t - 12}, 0.5);
    text("centroid error (mm)", {w - r - 110, t - 12}, 0.5);
    const cv::Scalar tpr_c(200, 60, 30);  // BGR, as imwrite expects
    const cv::Scalar ppv_c(30, 120, 220);
    const cv::Scalar err_c(120, 120, 120);
    for (std::size_t i = 1; i < rows.size(); ++i) {
      const Row& p = rows[i - 1];
      const Row& q = rows[i];
      cv::line(img, {X(p.threshold), Y(p.tpr)}, {X(q.threshold), Y(q.tpr)}, tpr_c, 2, cv::LINE_AA);
      cv::line(img, {X(p.threshold), Y(p.ppv)}, {X(q.threshold), Y(q.ppv)}, ppv_c, 2, cv::LINE_AA);
      if (p.centroid_error && q.centroid_error) {
        cv::line(img, {X(p.threshold), Y(*p.centroid_error / e_max)}, {X(q.threshold), Y(*q.centroid_error / e_max)},
                 err_c, 1, cv::LINE_AA);
      }
    }
    cv::line(img, {X(rows[best].threshold), t}, {X(rows[best].threshold), h - b}, cv::Scalar(0, 160, 0), 1);
    char legend[160];
    std::snprintf(legend, sizeof legend, "best %.4g: TPR %.2f  PPV %.2f  error %s mm", rows[best].threshold,
                  rows[best].tpr, rows[best].ppv,
                  rows[best].centroid_error ? Num(*rows[best].centroid_error * 1000.0).substr(0, 5).c_str() : "-");
    text(legend, {l + 10, t + 20}, 0.5);
    cv::putText(img, "TPR", {l + 10, t + 42}, cv::FONT_HERSHEY_SIMPLEX, 0.5, tpr_c, 2);
    cv::putText(img, "PPV", {l + 60, t + 42}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ppv_c, 2);
    cv::putText(img, "centroid error", {l + 110, t + 42}, cv::FONT_HERSHEY_SIMPLEX, 0.5, err_c, 1);
    const std::string path = OutputPath(plot_file_);
    if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
  }

  rsoi::InputPort<rsoi::msg::Image>& map_values_;
  rsoi::InputPort<rsoi::msg::Image>& map_interpolated_;
  rsoi::InputPort<rsoi::msg::Transform>& local_to_robot_;
  rsoi::InputPort<rsoi::msg::TissueEstimate>& estimate_;
  rsoi::InputPort<rsoi::msg::Pose>& tool_pose_;

  std::optional<rsoi::phantom::Phantom> phantom_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double sample_depth_ = 0.0;
  double level_ = 0.5;
  double coverage_ = 0.5;
  Eigen::Vector2d roi_ = Eigen::Vector2d::Zero();
  double texel_ = 0.0005;
  int cols_ = 0;
  int rows_ = 0;
  std::vector<double> sweep_;
  std::string roc_file_;
  std::string plot_file_;
  std::string metrics_file_;
  std::string units_;
  std::optional<double> fixed_threshold_;
  bool interpolated_ = false;  // segment map_interpolated (when one arrived) rather than the blend
  std::string palpations_file_;
  std::string convergence_plot_file_;
  rsoi::lump_evaluation::PalpationScores scores_;

  std::optional<rsoi::msg::Image> last_;
  std::optional<rsoi::msg::Image> last_interpolated_;
  std::vector<std::pair<rsoi::TimeNs, Eigen::Vector3d>> tool_;
  Eigen::Isometry3d local_ = Eigen::Isometry3d::Identity();
  std::uint64_t palpations_ = 0;
  bool in_contact_ = false;
};

}  // namespace

RSOI_PLUGIN(LumpEvaluation, "lump_evaluation", "1.0.0")
