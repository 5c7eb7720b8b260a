#pragma once
// A synthetic palpation of Hunt-Crossley tissue as the testbed's force sensor sees it: the tool
// descends, contact is detected by the dissertation's rule (previous x current force > 0.002 N^2,
// so already x0 deep), then it indents with a ramp plus a small sinusoid. Seeded sensor noise
// and 1/320 N quantisation.
#include <cmath>
#include <random>
#include <vector>

#include "rsoi/estimation/contact_session.hpp"

namespace rsoi::estimation::testing {

struct Tissue {
  double k = 5000.0;
  double lambda = 50000.0;
  double n = 1.5;
  double a0 = 0.0;
  double Force(double depth, double rate) const {
    if (depth <= 0.0) return 0.0;
    const double f = std::pow(depth, n) * (k + lambda * rate);
    return f > 0.0 ? a0 + f : a0;
  }
};

struct Palpation {
  std::vector<Indentation> samples;  // from the detected onset on
  double true_offset = 0.0;          // depth at detection (m)
};

inline Palpation Palpate(const Tissue& tissue, double duration_s, double noise_n = 0.003, std::uint64_t seed = 1,
                         double wiggle_m = 0.0005, double wiggle_hz = 3.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double dt = 1e-3;
  const double start = -0.002;  // 2 mm above the surface
  Palpation p;
  double previous = 0.0;
  bool in_contact = false;
  double onset_depth = 0.0;
  double onset_time = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double t = i * dt;
    // Descend at 10 mm/s; after the surface, 5 mm/s plus a sinusoid (the operator's unevenness).
    const double t_surface = -start / 0.01;
    double depth = start + 0.01 * t;
    double rate = 0.01;
    if (t > t_surface) {
      const double u = t - t_surface;
      depth = 0.005 * u + wiggle_m * std::sin(2 * M_PI * wiggle_hz * u);
      rate = 0.005 + wiggle_m * 2 * M_PI * wiggle_hz * std::cos(2 * M_PI * wiggle_hz * u);
    }
    double f = tissue.Force(depth, rate) + noise_n * gauss(rng);
    f = std::round(f * 320.0) / 320.0;
    if (!in_contact && previous * f > 0.002) {
      in_contact = true;
      onset_depth = depth;
      onset_time = t;
      p.true_offset = depth;
    }
    previous = f;
    if (!in_contact) continue;
    if (t - onset_time > duration_s) break;
    Indentation s;
    s.x = depth - onset_depth;
    s.xdot = rate;
    s.f = f;
    if (p.samples.empty()) {
      s.f_onset = f;
      s.xdot_onset = rate;
    } else {
      s.f_onset = p.samples.front().f_onset;
      s.xdot_onset = p.samples.front().xdot_onset;
    }
    p.samples.push_back(s);
  }
  return p;
}

}  // namespace rsoi::estimation::testing
