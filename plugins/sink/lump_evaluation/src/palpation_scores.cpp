#include "palpation_scores.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace rsoi::lump_evaluation {

Spread SpreadOf(std::vector<double> v) {
  Spread s;
  s.count = v.size();
  if (v.empty()) return {NAN, NAN, 0};
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  s.median = v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
  s.max = v.back();
  return s;
}

void PalpationScores::Configure(const phantom::Phantom* phantom, const Eigen::Vector3d& origin, double sample_depth,
                                double x_c, double tolerance, double lump_level) {
  phantom_ = phantom;
  origin_ = origin;
  sample_depth_ = sample_depth;
  x_c_ = x_c;
  tolerance_ = tolerance;
  lump_level_ = lump_level;
  Reset();
}

void PalpationScores::Reset() {
  scores_.clear();
  scores_.reserve(1024);
  current_.reset();
}

void PalpationScores::Start(const msg::TissueEstimate& e) {
  PalpationScore p;
  p.onset_s = ToSeconds(e.header.stamp_ns);
  p.at = (e.contact_location - origin_).head<2>();
  const phantom::HuntCrossley t = phantom_->TissueAt(p.at.x(), p.at.y(), sample_depth_);
  p.lump_fraction = phantom_->LumpFraction(p.at.x(), p.at.y(), sample_depth_);
  p.lump = p.lump_fraction >= lump_level_;
  p.true_k = t.k;
  p.true_n = t.n;
  p.true_index = t.k * std::pow(x_c_, t.n);
  p.end_at = p.at;
  p.end_k = p.true_k;
  p.end_index = p.true_index;
  current_ = p;
  index_inside_since_s_.reset();
  k_inside_since_s_.reset();
}

double PalpationScores::IndexAt(const Eigen::Vector2d& at, double* k) const {
  const phantom::HuntCrossley t = phantom_->TissueAt(at.x(), at.y(), sample_depth_);
  *k = t.k;
  return t.k * std::pow(x_c_, t.n);
}

void PalpationScores::Add(const msg::TissueEstimate& e, const std::optional<Eigen::Vector3d>& tool) {
  const double now = ToSeconds(e.header.stamp_ns);
  if (e.in_contact && !current_ && e.contact_location.allFinite()) Start(e);
  if (e.in_contact && current_) {
    auto band = [&](double value, double truth, std::optional<double>* since) {
      const bool inside = std::abs(value - truth) <= tolerance_ * truth;
      if (!inside) since->reset();
      if (inside && !*since) *since = now;
    };
    band(e.stiffness_index, current_->true_index, &index_inside_since_s_);
    band(e.stiffness, current_->true_k, &k_inside_since_s_);
    if (e.converged && std::isfinite(e.stiffness_index)) {
      // The estimate is made when its value changes; an estimator that holds it (while the tool
      // unloads) made it where the tool was then, not where the tool is when it is republished.
      const bool made = !current_->mapped || e.stiffness_index != current_->index || e.stiffness != current_->k;
      current_->mapped = true;
      current_->index = e.stiffness_index;
      current_->k = e.stiffness;
      if (made && tool && tool->allFinite()) current_->end_at = (*tool - origin_).head<2>();
    }
    last_stamp_s_ = now;
  }
  if (!e.in_contact && current_) Finish(now);
}

void PalpationScores::Finish(double release_s) {
  PalpationScore& p = *current_;
  p.contact_s = release_s - p.onset_s;
  p.end_index = IndexAt(p.end_at, &p.end_k);
  p.slide_m = (p.end_at - p.at).norm();
  if (index_inside_since_s_) p.index_settled_s = *index_inside_since_s_ - p.onset_s;
  if (k_inside_since_s_) p.k_settled_s = *k_inside_since_s_ - p.onset_s;
  scores_.push_back(p);
  current_.reset();
}

Spread PalpationScores::IndexError(bool lump, bool at_contact) const {
  std::vector<double> v;
  for (const PalpationScore& p : scores_) {
    const double truth = at_contact ? p.true_index : p.end_index;
    if (p.mapped && p.lump == lump) v.push_back(std::abs(p.index - truth) / truth);
  }
  return SpreadOf(v);
}

Spread PalpationScores::StiffnessError(bool lump, bool at_contact) const {
  std::vector<double> v;
  for (const PalpationScore& p : scores_) {
    const double truth = at_contact ? p.true_k : p.end_k;
    if (p.mapped && p.lump == lump) v.push_back(std::abs(p.k - truth) / truth);
  }
  return SpreadOf(v);
}

Spread PalpationScores::Settled(bool lump, bool index, std::size_t* unsettled) const {
  std::vector<double> v;
  *unsettled = 0;
  for (const PalpationScore& p : scores_) {
    if (!p.mapped || p.lump != lump) continue;
    const std::optional<double>& s = index ? p.index_settled_s : p.k_settled_s;
    if (!s) ++*unsettled;
    v.push_back(s ? *s : p.contact_s);
  }
  return SpreadOf(v);
}

namespace {

std::string Opt(const std::optional<double>& v) {
  if (!v) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", *v);
  return b;
}

}  // namespace

void PalpationScores::WriteCsv(const std::string& path) const {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  std::fprintf(f,
               "onset_s,contact_s,x_m,y_m,lump_fraction,lump,true_k,true_n,true_K,mapped,K,k,K_error,k_error,"
               "K_settled_s,k_settled_s,end_x_m,end_y_m,slide_m,end_true_k,end_true_K,K_error_at_contact,"
               "k_error_at_contact\n");
  for (const PalpationScore& p : scores_) {
    std::fprintf(f,
                 "%.6f,%.6f,%.6f,%.6f,%.6g,%d,%.6g,%.6g,%.6g,%d,%.6g,%.6g,%.6g,%.6g,%s,%s,%.6f,%.6f,%.6g,%.6g,%.6g,"
                 "%.6g,%.6g\n",
                 p.onset_s, p.contact_s, p.at.x(), p.at.y(), p.lump_fraction, p.lump ? 1 : 0, p.true_k, p.true_n,
                 p.true_index, p.mapped ? 1 : 0, p.index, p.k, p.mapped ? p.index / p.end_index - 1.0 : NAN,
                 p.mapped ? p.k / p.end_k - 1.0 : NAN, Opt(p.index_settled_s).c_str(), Opt(p.k_settled_s).c_str(),
                 p.end_at.x(), p.end_at.y(), p.slide_m, p.end_k, p.end_index,
                 p.mapped ? p.index / p.true_index - 1.0 : NAN, p.mapped ? p.k / p.true_k - 1.0 : NAN);
  }
  std::fclose(f);
}

void PalpationScores::WritePlot(const std::string& path) const {
  const int w = 760, h = 460, l = 70, r = 30, t = 50, b = 60;
  const double t_max = 0.4;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto X = [&](double s) { return static_cast<int>(std::lround(l + std::clamp(s / t_max, 0.0, 1.0) * (w - l - r))); };
  auto Y = [&](double v) { return static_cast<int>(std::lround(h - b - std::clamp(v, 0.0, 1.0) * (h - t - b))); };
  const cv::Scalar ink(30, 30, 30), grid(225, 225, 225);
  for (int i = 0; i <= 10; ++i) cv::line(img, {l, Y(i / 10.0)}, {w - r, Y(i / 10.0)}, grid, 1);
  cv::rectangle(img, cv::Point(l, t), cv::Point(w - r, h - b), ink, 1);
  auto text = [&](const std::string& s, cv::Point p, double scale = 0.45, cv::Scalar c = cv::Scalar(30, 30, 30)) {
    cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
  };
  for (int i = 0; i <= 4; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", i / 4.0);
    text(buf, {l - 34, Y(i / 4.0) + 5});
    std::snprintf(buf, sizeof buf, "%.2f", t_max * i / 4.0);
    text(buf, {X(t_max * i / 4.0) - 16, h - b + 20});
  }
  cv::line(img, {X(0.2), t}, {X(0.2), h - b}, cv::Scalar(0, 160, 0), 1);
  char title[160];
  std::snprintf(title, sizeof title, "time from contact until the estimate stays within %.0f%% of the truth",
                tolerance_ * 100.0);
  text(title, {l, t - 28}, 0.5);
  text("time since contact (s); green line 0.2 s", {l + 200, h - 18}, 0.5);
  text("share of mapped palpations", {8, t - 8}, 0.45);
  struct Curve {
    bool lump;
    bool index;
    cv::Scalar colour;
    int thickness;
    const char* label;
  };
  const Curve curves[] = {{false, false, cv::Scalar(60, 160, 60), 2, "k, soft"},
                          {true, false, cv::Scalar(40, 40, 210), 2, "k, lump"},
                          {false, true, cv::Scalar(150, 210, 150), 1, "K, soft"},
                          {true, true, cv::Scalar(150, 150, 240), 1, "K, lump"}};
  int legend_y = t + 20;
  for (const Curve& c : curves) {
    std::vector<double> v;
    for (const PalpationScore& p : scores_) {
      if (!p.mapped || p.lump != c.lump) continue;
      const std::optional<double>& s = c.index ? p.index_settled_s : p.k_settled_s;
      v.push_back(s ? *s : INFINITY);
    }
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    std::vector<cv::Point> pts{{X(0.0), Y(0.0)}};
    for (std::size_t i = 0; i < v.size() && std::isfinite(v[i]); ++i) {
      const double share_before = static_cast<double>(i) / static_cast<double>(v.size());
      const double share_after = static_cast<double>(i + 1) / static_cast<double>(v.size());
      pts.push_back({X(v[i]), Y(share_before)});
      pts.push_back({X(v[i]), Y(share_after)});
    }
    pts.push_back({X(t_max), pts.back().y});
    cv::polylines(img, pts, false, c.colour, c.thickness, cv::LINE_AA);
    const Spread s = SpreadOf(v);
    char buf[120];
    std::snprintf(buf, sizeof buf, "%s (%zu): median %.3f s, max %s", c.label, v.size(), s.median,
                  std::isfinite(s.max) ? (std::to_string(s.max).substr(0, 5) + " s").c_str() : "never");
    text(buf, {w - r - 330, Y(0.0) - 100 + (legend_y - t - 20)}, 0.45, c.colour);
    legend_y += 18;
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

}  // namespace rsoi::lump_evaluation
