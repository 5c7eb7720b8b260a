#include "rsoi/tissue/synthetic.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace rsoi::tissue {

Trial SyntheticTrial(ModelId model, const Eigen::VectorXd& theta_si, const SyntheticOptions& o, Region region,
                     std::string name) {
  Trial trial;
  trial.name = std::move(name);
  trial.region = region;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise_std);
  const double w = 2.0 * std::numbers::pi * o.cycles / o.duration;
  const double w2 = 2.7 * w;
  const double a = o.depth / 1.3;
  const auto n = static_cast<std::size_t>(std::llround(o.duration * o.rate_hz));
  for (std::size_t i = 1; i <= n; ++i) {
    const double t = static_cast<double>(i) / o.rate_hz;
    Sample s;
    s.x = a * (0.5 * (1.0 - std::cos(w * t)) + 0.15 * (1.0 - std::cos(w2 * t)));
    s.xdot = a * (0.5 * w * std::sin(w * t) + 0.15 * w2 * std::sin(w2 * t));
    s.xddot = a * (0.5 * w * w * std::cos(w * t) + 0.15 * w2 * w2 * std::cos(w2 * t));
    s.f = Force(model, theta_si, s) + (o.noise_std > 0.0 ? noise(rng) : 0.0);
    trial.t.push_back(t);
    trial.samples.push_back(s);
  }
  return trial;
}

}  // namespace rsoi::tissue
