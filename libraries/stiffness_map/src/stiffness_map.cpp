#include "rsoi/stiffness_map/stiffness_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include <opencv2/imgproc.hpp>

namespace rsoi::stiffness_map {

double StiffnessFraction(double k, double k_min, double k_max) {
  if (!(k_max > k_min) || !std::isfinite(k)) return 0.0;
  return std::clamp((k - k_min) / (k_max - k_min), 0.0, 1.0);
}

double HueDegrees(double fraction) { return 120.0 * (1.0 - std::clamp(fraction, 0.0, 1.0)); }

double SigmaForRadius(double radius) { return radius * radius / std::log(2.0); }

cv::Vec3b HslColour(double hue_deg, double s) {
  cv::Mat hls(1, 1, CV_32FC3, cv::Scalar(hue_deg, 0.5, std::clamp(s, 0.0, 1.0)));
  cv::Mat rgb;
  cv::cvtColor(hls, rgb, cv::COLOR_HLS2RGB);
  const cv::Vec3f c = rgb.at<cv::Vec3f>(0, 0);
  return {cv::saturate_cast<std::uint8_t>(c[0] * 255.0f), cv::saturate_cast<std::uint8_t>(c[1] * 255.0f),
          cv::saturate_cast<std::uint8_t>(c[2] * 255.0f)};
}

Accumulator::Accumulator(int width, int height, double floor)
    : width_(std::max(width, 0)),
      height_(std::max(height, 0)),
      floor_(std::clamp(floor, 1e-9, 1.0)),
      sum_h_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), 0.0f),
      sum_hk_(sum_h_.size(), 0.0f) {}

void Accumulator::Clear() {
  std::fill(sum_h_.begin(), sum_h_.end(), 0.0f);
  std::fill(sum_hk_.begin(), sum_hk_.end(), 0.0f);
  touched_ = cv::Rect();
}

cv::Rect Accumulator::Window(const Splat& s) const {
  if (!(s.sigma > 0.0) || !std::isfinite(s.x) || !std::isfinite(s.y)) return {};
  const double reach = std::sqrt(s.sigma * std::log(1.0 / floor_));
  const double x0 = std::max(0.0, std::floor(s.x - reach));
  const double y0 = std::max(0.0, std::floor(s.y - reach));
  const double x1 = std::min(static_cast<double>(width_), std::ceil(s.x + reach) + 1.0);
  const double y1 = std::min(static_cast<double>(height_), std::ceil(s.y + reach) + 1.0);
  if (x1 <= x0 || y1 <= y0) return {};
  return {static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0), static_cast<int>(y1 - y0)};
}

namespace {
// h of a circle at cell (x, y), 0 below the floor.
inline double Weight(const Splat& s, int x, int y, double floor) {
  const double dx = x - s.x;
  const double dy = y - s.y;
  const double h = std::exp(-(dx * dx + dy * dy) / s.sigma);
  return h >= floor ? h : 0.0;
}
}  // namespace

void Accumulator::Add(const Splat& s) {
  const cv::Rect w = Window(s);
  if (w.empty()) return;
  const auto k = static_cast<float>(s.stiffness);
  for (int y = w.y; y < w.y + w.height; ++y) {
    for (int x = w.x; x < w.x + w.width; ++x) {
      const auto h = static_cast<float>(Weight(s, x, y, floor_));
      sum_h_[Index(x, y)] += h;
      sum_hk_[Index(x, y)] += h * k;
    }
  }
  touched_ = touched_.empty() ? w : (touched_ | w);
}

namespace {

struct Cell {
  float h;
  float hk;
};

inline Cell Sum(const Accumulator& acc, const std::optional<Splat>& extra, const cv::Rect& extra_window, int x, int y) {
  Cell c{acc.sum_h(x, y), acc.sum_hk(x, y)};
  if (extra && extra_window.contains({x, y})) {
    const auto h = static_cast<float>(Weight(*extra, x, y, acc.floor()));
    c.h += h;
    c.hk += h * static_cast<float>(extra->stiffness);
  }
  return c;
}

}  // namespace

void Composite(const cv::Mat& video, const Accumulator& acc, const std::optional<Splat>& extra, const Style& style,
               Scratch& scratch, cv::Mat& out) {
  CV_Assert(video.type() == CV_8UC3 && video.cols == acc.width() && video.rows == acc.height());
  video.copyTo(out);
  cv::Rect roi = acc.touched();
  const cv::Rect extra_window = extra ? acc.Window(*extra) : cv::Rect();
  if (!extra_window.empty()) roi = roi.empty() ? extra_window : (roi | extra_window);
  if (roi.empty()) return;
  scratch.hls.create(roi.height, roi.width, CV_32FC3);
  scratch.mask.create(roi.height, roi.width, CV_8UC1);
  const auto cutoff = static_cast<float>(style.cutoff);
  for (int r = 0; r < roi.height; ++r) {
    auto* hls = scratch.hls.ptr<cv::Vec3f>(r);
    auto* m = scratch.mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < roi.width; ++c) {
      const Cell s = Sum(acc, extra, extra_window, roi.x + c, roi.y + r);
      const double k = s.h > 0.0f ? static_cast<double>(s.hk / s.h) : style.k_min;
      m[c] = s.h >= cutoff ? 1 : 0;
      hls[c] = cv::Vec3f(static_cast<float>(HueDegrees(StiffnessFraction(k, style.k_min, style.k_max))), 0.5f,
                         std::min(1.0f, s.h));
    }
  }
  // The HLS -> RGB conversion is OpenCV's.
  cv::cvtColor(scratch.hls, scratch.rgb, cv::COLOR_HLS2RGB);
  const auto a = static_cast<float>(style.alpha);
  for (int r = 0; r < roi.height; ++r) {
    const auto* rgb = scratch.rgb.ptr<cv::Vec3f>(r);
    const auto* m = scratch.mask.ptr<std::uint8_t>(r);
    auto* o = out.ptr<cv::Vec3b>(roi.y + r) + roi.x;
    for (int c = 0; c < roi.width; ++c) {
      if (m[c] == 0) continue;
      for (int ch = 0; ch < 3; ++ch) {
        o[c][ch] = cv::saturate_cast<std::uint8_t>((1.0f - a) * static_cast<float>(o[c][ch]) + a * 255.0f * rgb[c][ch]);
      }
    }
  }
}

void DrawColourBar(cv::Mat& rgb, const cv::Rect& rect, const Style& style, const std::string& units) {
  const cv::Rect r = rect & cv::Rect(0, 0, rgb.cols, rgb.rows);
  if (r.empty()) return;
  for (int y = r.y; y < r.y + r.height; ++y) {
    const double f = r.height > 1 ? 1.0 - static_cast<double>(y - r.y) / (r.height - 1) : 1.0;
    const cv::Vec3b c = HslColour(HueDegrees(f), 1.0);
    for (int x = r.x; x < r.x + r.width; ++x) rgb.at<cv::Vec3b>(y, x) = c;
  }
  cv::rectangle(rgb, r, cv::Scalar(20, 20, 20), 1);
  char top[64];
  char bottom[64];
  std::snprintf(top, sizeof top, "%.4g", style.k_max);
  std::snprintf(bottom, sizeof bottom, "%.4g", style.k_min);
  const double scale = std::clamp(r.height / 400.0, 0.35, 0.8);
  const int x_text = r.x + r.width + 4;
  const cv::Scalar ink(20, 20, 20);
  cv::putText(rgb, top, {x_text, r.y + 12}, cv::FONT_HERSHEY_SIMPLEX, scale, ink, 1, cv::LINE_AA);
  cv::putText(rgb, bottom, {x_text, r.y + r.height}, cv::FONT_HERSHEY_SIMPLEX, scale, ink, 1, cv::LINE_AA);
  if (!units.empty()) {
    cv::putText(rgb, units, {x_text, r.y + r.height / 2}, cv::FONT_HERSHEY_SIMPLEX, scale, ink, 1, cv::LINE_AA);
  }
}

cv::Mat RenderMap(const Accumulator& acc, const Style& style, int scale, const std::string& units) {
  scale = std::max(scale, 1);
  const cv::Mat grey(acc.height(), acc.width(), CV_8UC3, cv::Scalar(235, 235, 235));
  Style opaque = style;
  opaque.alpha = 1.0;
  Scratch scratch;
  cv::Mat map;
  Composite(grey, acc, std::nullopt, opaque, scratch, map);
  cv::flip(map, map, 0);  // row 0 = largest y: +y up, as the camera looks along +y
  cv::Mat big;
  cv::resize(map, big, {map.cols * scale, map.rows * scale}, 0, 0, cv::INTER_NEAREST);
  const int bar_w = std::max(16, big.rows / 16);
  const int margin = 10;
  cv::Mat canvas(big.rows + 2 * margin, big.cols + bar_w + 130 + 3 * margin, CV_8UC3, cv::Scalar(255, 255, 255));
  big.copyTo(canvas(cv::Rect(margin, margin, big.cols, big.rows)));
  cv::rectangle(canvas, cv::Rect(margin - 1, margin - 1, big.cols + 2, big.rows + 2), cv::Scalar(120, 120, 120), 1);
  DrawColourBar(canvas, cv::Rect(big.cols + 2 * margin, margin, bar_w, big.rows), style, units);
  return canvas;
}

}  // namespace rsoi::stiffness_map

namespace rsoi::stiffness_map {

cv::Mat InterpolateLinear(const std::vector<Sample>& samples, int width, int height) {
  cv::Mat out(std::max(height, 0), std::max(width, 0), CV_32FC2, cv::Scalar(0.0f, 0.0f));
  // Distinct points (closer than 1e-3 cells: one point, the mean of their values).
  std::vector<Sample> points;
  std::vector<int> counts;
  for (const Sample& s : samples) {
    if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.stiffness)) continue;
    auto same = std::find_if(points.begin(), points.end(),
                             [&](const Sample& p) { return std::hypot(p.x - s.x, p.y - s.y) < 1e-3; });
    if (same == points.end()) {
      points.push_back(s);
      counts.push_back(1);
    } else {
      const auto i = static_cast<std::size_t>(same - points.begin());
      same->stiffness = (same->stiffness * counts[i] + s.stiffness) / (counts[i] + 1);
      ++counts[i];
    }
  }
  if (points.size() < 3 || out.empty()) return out;
  double x0 = points[0].x, x1 = x0, y0 = points[0].y, y1 = y0;
  for (const Sample& p : points) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  // Subdiv2D works in float, in a rectangle that must hold every point: the samples' bounding
  // box with a margin, in coordinates relative to its corner.
  const double ox = x0 - 1.0;
  const double oy = y0 - 1.0;
  cv::Subdiv2D subdiv(
      cv::Rect(0, 0, static_cast<int>(std::ceil(x1 - ox)) + 2, static_cast<int>(std::ceil(y1 - oy)) + 2));
  std::map<std::pair<float, float>, double> value_of;  // Subdiv2D keeps the inserted points exactly
  for (const Sample& p : points) {
    const cv::Point2f q(static_cast<float>(p.x - ox), static_cast<float>(p.y - oy));
    subdiv.insert(q);
    value_of[{q.x, q.y}] = p.stiffness;
  }
  // The triangles between samples (getTriangleList leaves out those with an outer, virtual vertex).
  std::vector<cv::Vec6f> triangles;
  subdiv.getTriangleList(triangles);
  for (const cv::Vec6f& t : triangles) {
    cv::Point2d v[3];
    double k[3];
    bool known = true;
    for (int i = 0; i < 3; ++i) {
      const auto it = value_of.find({t[2 * i], t[2 * i + 1]});
      known = known && it != value_of.end();
      if (!known) break;
      v[i] = cv::Point2d(t[2 * i] + ox, t[2 * i + 1] + oy);
      k[i] = it->second;
    }
    if (!known) continue;
    const double area = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (v[1].y - v[0].y);
    if (!(std::abs(area) > 1e-9)) continue;
    const int cx0 = std::max(0, static_cast<int>(std::ceil(std::min({v[0].x, v[1].x, v[2].x}) - 1e-9)));
    const int cx1 = std::min(out.cols - 1, static_cast<int>(std::floor(std::max({v[0].x, v[1].x, v[2].x}) + 1e-9)));
    const int cy0 = std::max(0, static_cast<int>(std::ceil(std::min({v[0].y, v[1].y, v[2].y}) - 1e-9)));
    const int cy1 = std::min(out.rows - 1, static_cast<int>(std::floor(std::max({v[0].y, v[1].y, v[2].y}) + 1e-9)));
    for (int y = cy0; y <= cy1; ++y) {
      auto* row = out.ptr<cv::Vec2f>(y);
      for (int x = cx0; x <= cx1; ++x) {
        if (row[x][1] > 0.0f) continue;  // on an edge already filled by its neighbour: the same value
        const double l1 = ((v[2].x - v[0].x) * (y - v[0].y) - (x - v[0].x) * (v[2].y - v[0].y)) / -area;
        const double l2 = ((v[1].x - v[0].x) * (y - v[0].y) - (x - v[0].x) * (v[1].y - v[0].y)) / area;
        const double l0 = 1.0 - l1 - l2;
        const double eps = -1e-9;
        if (l0 < eps || l1 < eps || l2 < eps) continue;
        row[x] = cv::Vec2f(static_cast<float>(l0 * k[0] + l1 * k[1] + l2 * k[2]), 1.0f);
      }
    }
  }
  return out;
}

}  // namespace rsoi::stiffness_map
