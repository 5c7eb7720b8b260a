#include "plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace rsoi::teleoperation::plots {

namespace {

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrey(200, 200, 200);

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, kBlack, 1, cv::LINE_AA);
}

cv::Scalar Jet(double t) {
  cv::Mat one(1, 1, CV_8UC1, cv::Scalar(std::clamp(t, 0.0, 1.0) * 255.0));
  cv::Mat rgb;
  cv::applyColorMap(one, rgb, cv::COLORMAP_JET);
  const cv::Vec3b c = rgb.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

// One axes box: data x (log10 omega) and y into the rectangle.
struct Axes {
  cv::Rect box;
  double x0, x1, y0, y1;
  cv::Point At(double x, double y) const {
    const double u = (x - x0) / (x1 - x0), v = (y - y0) / (y1 - y0);
    return {box.x + static_cast<int>(std::lround(u * box.width)),
            box.y + box.height - static_cast<int>(std::lround(v * box.height))};
  }
};

void Frame(cv::Mat& img, const Axes& a, const std::string& ylabel, bool xlabels, double step) {
  cv::rectangle(img, a.box, kBlack, 1);
  for (int d = static_cast<int>(std::ceil(a.x0)); d <= static_cast<int>(std::floor(a.x1)); ++d) {
    cv::line(img, a.At(d, a.y0), a.At(d, a.y1), kGrey, 1);
    if (xlabels) Text(img, "1e" + std::to_string(d), a.At(d, a.y0) + cv::Point(-14, 18), 0.4);
  }
  for (double y = a.y0; y <= a.y1 + 1e-9; y += step) {
    cv::line(img, a.At(a.x0, y), a.At(a.x1, y), kGrey, 1);
    Text(img, Fixed(y, 0), a.At(a.x0, y) + cv::Point(-44, 4), 0.4);
  }
  Text(img, ylabel, cv::Point(a.box.x - 60, a.box.y - 8));
}

void Draw(cv::Mat& img, const Axes& a, const Eigen::VectorXd& w, const Eigen::VectorXd& y, const cv::Scalar& colour,
          bool thick, bool dashed) {
  for (Eigen::Index i = 1; i < w.size(); ++i) {
    if (dashed && (i / 6) % 2 == 1) continue;
    const double ya = std::clamp(y[i - 1], a.y0, a.y1), yb = std::clamp(y[i], a.y0, a.y1);
    cv::line(img, a.At(std::log10(w[i - 1]), ya), a.At(std::log10(w[i]), yb), colour, thick ? 3 : 1, cv::LINE_AA);
  }
}

std::pair<double, double> Span(const std::vector<std::vector<Curve>>& panels, bool phase) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : panels) {
    for (const Curve& c : p) {
      const Eigen::VectorXd& v = phase ? c.phase_deg : c.magnitude_db;
      lo = std::min(lo, v.minCoeff());
      hi = std::max(hi, v.maxCoeff());
    }
  }
  const double unit = phase ? 45.0 : 20.0;
  lo = std::floor(lo / unit) * unit;
  hi = std::ceil(hi / unit) * unit;
  if (hi - lo < 2 * unit) hi = lo + 2 * unit;
  return {std::max(lo, phase ? -270.0 : -80.0), std::min(hi, phase ? 270.0 : 40.0)};
}

}  // namespace

void WriteBode(const std::string& path, const std::string& title, const std::vector<std::string>& panel_titles,
               const std::vector<std::vector<Curve>>& panels) {
  const int pw = 520, ph = 230, left = 80, top = 75;
  cv::Mat img(top + 2 * (ph + 50) + 40, static_cast<int>(panels.size()) * (pw + left + 30) + 10, CV_8UC3,
              cv::Scalar(255, 255, 255));
  Text(img, title, cv::Point(10, 20), 0.55);
  const auto [m0, m1] = Span(panels, false);
  const auto [p0, p1] = Span(panels, true);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const int x = left + static_cast<int>(k) * (pw + left + 30);
    const Eigen::VectorXd& w = panels[k].front().omega_rad_s;
    const double w0 = std::log10(w[0]), w1 = std::log10(w[w.size() - 1]);
    const Axes mag{{x, top, pw, ph}, w0, w1, m0, m1};
    const Axes pha{{x, top + ph + 50, pw, ph}, w0, w1, p0, p1};
    Frame(img, mag, "magnitude (dB)", false, 20.0);
    Frame(img, pha, "phase (deg)", true, 45.0);
    Text(img, panel_titles[k], cv::Point(x + pw / 2 - 60, top - 25), 0.5);
    Text(img, "frequency (rad/s)", cv::Point(x + pw / 2 - 60, top + 2 * ph + 50 + 36));
    const std::size_t n = panels[k].size();
    for (std::size_t c = 0; c < n; ++c) {
      const Curve& curve = panels[k][c];
      const cv::Scalar colour =
          curve.thick ? kBlack
                      : Jet(n <= 1 ? 0.0 : 0.1 + 0.8 * static_cast<double>(c) / (static_cast<double>(n) - 1.0));
      Draw(img, mag, curve.omega_rad_s, curve.magnitude_db, colour, curve.thick, curve.dashed);
      Draw(img, pha, curve.omega_rad_s, curve.phase_deg, colour, curve.thick, curve.dashed);
      const cv::Point legend(x + pw - 130, top + 16 + 15 * static_cast<int>(c));
      cv::line(img, legend, legend + cv::Point(20, 0), colour, curve.thick ? 3 : 2);
      Text(img, curve.label, legend + cv::Point(26, 4), 0.4);
    }
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": could not write the PNG");
}

void WriteMaps(const std::string& path, const std::vector<Map>& maps) {
  const int cell = 6, left = 70, top = 50, bar = 20;
  int width = 10, height = 0;
  for (const Map& m : maps) {
    width += left + static_cast<int>(m.alphas.size()) * cell + bar + 90;
    height = std::max(height, top + static_cast<int>(m.betas.size()) * cell + 60);
  }
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  int x = left;
  for (const Map& m : maps) {
    const int nx = static_cast<int>(m.alphas.size()), ny = static_cast<int>(m.betas.size());
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (Eigen::Index i = 0; i < m.values.size(); ++i) {
      const double v = m.values.data()[i];
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
    if (m.binary) lo = 0.0, hi = 1.0;
    bool any_infinite = false;
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        const double v = m.values(i, j);
        if (std::isnan(v)) continue;  // unstable: white, as in the dissertation
        const cv::Rect r(x + i * cell, top + (ny - 1 - j) * cell, cell, cell);
        if (std::isinf(v)) {  // e.g. an infinite margin: grey, outside the colour scale
          cv::rectangle(img, r, cv::Scalar(160, 160, 160), cv::FILLED);
          any_infinite = true;
          continue;
        }
        const double t = m.binary ? 0.25 : (hi > lo ? (v - lo) / (hi - lo) : 0.5);
        cv::rectangle(img, r, Jet(t), cv::FILLED);
      }
    }
    const cv::Rect box(x, top, nx * cell, ny * cell);
    cv::rectangle(img, box, kBlack, 1);
    Text(img, m.title, cv::Point(x - 40, 20), 0.45);
    Text(img, "alpha " + Fixed(m.alphas[0], 1) + " .. " + Fixed(m.alphas[nx - 1], 1),
         cv::Point(x, top + ny * cell + 20));
    Text(img, Fixed(m.betas[ny - 1], 1), cv::Point(x - 32, top + 8), 0.4);
    Text(img, "beta", cv::Point(x - 50, top + ny * cell / 2), 0.4);
    Text(img, Fixed(m.betas[0], 1), cv::Point(x - 32, top + ny * cell), 0.4);
    if (!m.binary && std::isfinite(lo)) {
      const int bx = x + nx * cell + 12;
      for (int k = 0; k < ny * cell; ++k) {
        cv::line(img, {bx, top + k}, {bx + bar, top + k}, Jet(1.0 - static_cast<double>(k) / (ny * cell)));
      }
      Text(img, Fixed(hi, 3), cv::Point(bx + bar + 3, top + 8), 0.4);
      Text(img, Fixed(lo, 3), cv::Point(bx + bar + 3, top + ny * cell), 0.4);
    } else if (m.binary) {
      Text(img, "coloured: stable, white: unstable", cv::Point(x, top + ny * cell + 40), 0.4);
    }
    if (any_infinite) Text(img, "grey: infinite, white: unstable", cv::Point(x, top + ny * cell + 40), 0.4);
    x += nx * cell + left + bar + 90;
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": could not write the PNG");
}

}  // namespace rsoi::teleoperation::plots
