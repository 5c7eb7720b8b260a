// Geometry, tissue and ray casting of a Phantom. Loading and validation are in phantom_load.cpp,
// the texture in texture.cpp.
#include "rsoi/phantom/phantom.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace rsoi::phantom {
namespace {

// Smoothstep on [0, 1] and its derivative.
double Smooth(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}
double SmoothDerivative(double u) { return u <= 0.0 || u >= 1.0 ? 0.0 : 6.0 * u * (1.0 - u); }

// The roll-off factor along one axis over [0, size] with edge width e, and its derivative.
std::pair<double, double> Taper(double s, double size, double e) {
  if (e <= 0.0) return {1.0, 0.0};
  const double a = Smooth(s / e);
  const double b = Smooth((size - s) / e);
  const double da = SmoothDerivative(s / e) / e;
  const double db = -SmoothDerivative((size - s) / e) / e;
  return {a * b, da * b + a * db};
}

}  // namespace

double HuntCrossley::Force(double x, double xdot) const {
  if (x <= 0.0) return 0.0;
  const double xn = std::pow(x, n);
  return std::max(0.0, k * xn + lambda * xn * xdot);
}

Phantom::Phantom(PhantomSpec spec) : spec_(std::move(spec)) {
  // Bounds for the ray marcher and the bounding box, from a fine grid of the analytic surface.
  constexpr int kGrid = 400;
  for (int i = 0; i <= kGrid; ++i) {
    for (int j = 0; j <= kGrid; ++j) {
      const double x = spec_.width_m * i / kGrid;
      const double y = spec_.depth_m * j / kGrid;
      Eigen::Vector2d g;
      height_m_ = std::max(height_m_, Surface(x, y, &g));
      max_slope_ = std::max(max_slope_, g.norm());
    }
  }
  for (const Bump& b : spec_.bumps) {
    if (InFootprint(b.center_m.x(), b.center_m.y()))
      height_m_ = std::max(height_m_, Height(b.center_m.x(), b.center_m.y()));
  }
  max_slope_ = 1.25 * max_slope_ + 1e-3;
  const Eigen::Vector2d c = spec_.lump_center_m;
  lump_center_3d_ = {c.x(), c.y(), Height(c.x(), c.y()) - spec_.lump_depth_m};
}

bool Phantom::InFootprint(double x, double y) const {
  return x >= 0.0 && x <= spec_.width_m && y >= 0.0 && y <= spec_.depth_m;
}

double Phantom::Surface(double x, double y, Eigen::Vector2d* gradient) const {
  if (gradient != nullptr) gradient->setZero();
  if (!InFootprint(x, y)) return 0.0;
  double body = spec_.base_m;
  Eigen::Vector2d body_grad = Eigen::Vector2d::Zero();
  for (const Bump& b : spec_.bumps) {
    const double u = (x - b.center_m.x()) / b.sigma_m.x();
    const double v = (y - b.center_m.y()) / b.sigma_m.y();
    const double g = b.height_m * std::exp(-0.5 * (u * u + v * v));
    body += g;
    body_grad += Eigen::Vector2d(-g * u / b.sigma_m.x(), -g * v / b.sigma_m.y());
  }
  const auto [tx, dtx] = Taper(x, spec_.width_m, spec_.edge_m);
  const auto [ty, dty] = Taper(y, spec_.depth_m, spec_.edge_m);
  const double h = tx * ty * body;
  if (h <= 0.0) return 0.0;
  if (gradient != nullptr) {
    *gradient = Eigen::Vector2d(dtx * ty * body + tx * ty * body_grad.x(), tx * dty * body + tx * ty * body_grad.y());
  }
  return h;
}

double Phantom::Height(double x, double y) const { return Surface(x, y, nullptr); }

Eigen::Vector2d Phantom::Gradient(double x, double y) const {
  Eigen::Vector2d g;
  Surface(x, y, &g);
  return g;
}

Eigen::Vector3d Phantom::Normal(double x, double y) const {
  const Eigen::Vector2d g = Gradient(x, y);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

double Phantom::LumpFraction(double x, double y, double depth) const {
  const Eigen::Vector3d p(x, y, Height(x, y) - depth);
  const double outside = (p - lump_center_3d_).norm() - spec_.lump_radius_m;
  if (outside <= 0.0) return 1.0;
  if (spec_.lump_blend_m <= 0.0) return 0.0;
  return 1.0 - Smooth(outside / spec_.lump_blend_m);
}

HuntCrossley Phantom::TissueAt(double x, double y, double depth) const {
  const double a = LumpFraction(x, y, depth);
  const HuntCrossley& s = spec_.soft;
  const HuntCrossley& l = spec_.lump;
  return {s.k + a * (l.k - s.k), s.lambda + a * (l.lambda - s.lambda), s.n + a * (l.n - s.n)};
}

std::optional<double> Phantom::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                         double t_max) const {
  if (!(t_max >= 0.0) || !origin.allFinite() || !dir.allFinite() || dir.squaredNorm() == 0.0) return std::nullopt;
  // Clip to the bounding box (slab method).
  const Eigen::Vector3d lo(0.0, 0.0, 0.0);
  const Eigen::Vector3d hi(spec_.width_m, spec_.depth_m, height_m_ * 1.001 + 1e-6);
  double t0 = 0.0;
  double t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    if (dir[a] == 0.0) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return std::nullopt;
      continue;
    }
    double ta = (lo[a] - origin[a]) / dir[a];
    double tb = (hi[a] - origin[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return std::nullopt;
  const auto gap = [&](double t) {
    const Eigen::Vector3d p = origin + t * dir;
    return p.z() - Height(p.x(), p.y());
  };
  double f = gap(t0);
  if (f <= 0.0 && t0 > 0.0) return t0;  // entered through a side wall below the surface
  // Safe marching: the gap changes no faster than `rate` per unit t, so a step of |f| / rate
  // cannot jump over a crossing; a sign change is refined by bisection.
  const double rate = std::abs(dir.z()) + max_slope_ * dir.head<2>().norm();
  const double min_step = 1e-7 / dir.norm();
  constexpr double kHitTolerance = 1e-9;
  double t = t0;
  for (int i = 0; i < 100000 && t <= t1; ++i) {
    if (std::abs(f) <= kHitTolerance) return t;
    const double t_next = std::min(t1, t + std::max(std::abs(f) / rate, min_step));
    const double f_next = gap(t_next);
    if ((f > 0.0) != (f_next > 0.0)) {
      double a = t;
      double b = t_next;
      const bool above = f > 0.0;
      for (int k = 0; k < 60; ++k) {
        const double m = 0.5 * (a + b);
        ((gap(m) > 0.0) == above ? a : b) = m;
      }
      return b;
    }
    if (t_next >= t1) break;
    t = t_next;
    f = f_next;
  }
  return std::nullopt;
}

}  // namespace rsoi::phantom
