#include "rsoi/teleoperation/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rsoi::teleoperation {

namespace {
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// Linear interpolation of y at the zero of f between grid points k and k+1, in log frequency.
double LogOmegaAtZero(const Eigen::VectorXd& omega, int k, double f0, double f1) {
  const double t = f0 / (f0 - f1);
  return std::exp(std::log(omega[k]) + t * (std::log(omega[k + 1]) - std::log(omega[k])));
}
}  // namespace

Eigen::VectorXd LogFrequencies(double lo_rad_s, double hi_rad_s, int n) {
  Eigen::VectorXd w(n);
  for (int i = 0; i < n; ++i) {
    w[i] = lo_rad_s * std::pow(hi_rad_s / lo_rad_s, n == 1 ? 0.0 : static_cast<double>(i) / (n - 1));
  }
  return w;
}

Eigen::VectorXd Range(double lo, double hi, double step) {
  const int n = static_cast<int>(std::floor((hi - lo) / step + 1e-9)) + 1;
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = lo + step * i;
  return v;
}

Bode BodeOf(const Rational& t, const Eigen::VectorXd& omega_rad_s) {
  Bode b;
  b.omega_rad_s = omega_rad_s;
  b.magnitude_db.resize(omega_rad_s.size());
  b.phase_deg.resize(omega_rad_s.size());
  double previous = 0.0;
  for (Eigen::Index i = 0; i < omega_rad_s.size(); ++i) {
    const std::complex<double> v = t.AtFrequency(omega_rad_s[i]);
    b.magnitude_db[i] = 20.0 * std::log10(std::abs(v));
    double phase = std::arg(v) * kDegPerRad;
    if (i > 0) phase += 360.0 * std::round((previous - phase) / 360.0);
    b.phase_deg[i] = previous = phase;
  }
  return b;
}

double StabilityRadius(const Rational& open_loop, const Eigen::VectorXd& omega_rad_s) {
  double r = std::numeric_limits<double>::infinity();
  for (double w : omega_rad_s) r = std::min(r, std::abs(1.0 + open_loop.AtFrequency(w)));
  return r;
}

Margins MarginsOf(const Rational& open_loop, const Eigen::VectorXd& omega_rad_s) {
  Margins m;
  const Eigen::Index n = omega_rad_s.size();
  Eigen::VectorXcd l(n);
  for (Eigen::Index i = 0; i < n; ++i) l[i] = open_loop.AtFrequency(omega_rad_s[i]);
  for (int k = 0; k + 1 < n; ++k) {
    // Gain crossover: log|L| changes sign.
    const double g0 = std::log(std::abs(l[k])), g1 = std::log(std::abs(l[k + 1]));
    if ((g0 > 0.0) != (g1 > 0.0)) {
      const double w = LogOmegaAtZero(omega_rad_s, k, g0, g1);
      const double pm = 180.0 + std::arg(open_loop.AtFrequency(w)) * kDegPerRad;
      if (pm < m.phase_margin_deg) {
        m.phase_margin_deg = pm;
        m.gain_crossover_rad_s = w;
      }
    }
    // Phase crossover: L crosses the negative real axis (Im L changes sign where Re L < 0).
    const double i0 = l[k].imag(), i1 = l[k + 1].imag();
    if ((i0 > 0.0) != (i1 > 0.0) && l[k].real() < 0.0 && l[k + 1].real() < 0.0) {
      const double w = LogOmegaAtZero(omega_rad_s, k, i0, i1);
      const double gm = 1.0 / std::abs(open_loop.AtFrequency(w));
      if (gm < m.gain_margin) {
        m.gain_margin = gm;
        m.phase_crossover_rad_s = w;
      }
    }
  }
  return m;
}

double AveragedTrackingError(const Rational& t, const Eigen::VectorXd& band_rad_s, double amplitude) {
  double sum = 0.0;
  for (double w : band_rad_s) sum += std::abs(1.0 - t.AtFrequency(w));
  return amplitude * sum / static_cast<double>(band_rad_s.size());
}

Mode LightestMode(const Polynomial& characteristic) {
  Mode m;
  for (const std::complex<double>& r : characteristic.Roots()) {
    const double zeta = std::abs(r) == 0.0 ? 0.0 : -r.real() / std::abs(r);
    if (zeta < m.damping_ratio) m = {zeta, std::abs(r)};
  }
  return m;
}

Plant PureMasses(Plant plant) {
  plant.master_damping_ns_per_m = plant.slave_damping_ns_per_m = 0.0;
  return plant;
}

bool ControllerIIStableByEq345(const Plant& p, const Estimates& e) {
  const double dm = (1.0 - e.alpha) * p.master_mass_kg, dke = (1.0 - e.delta) * p.env_stiffness_n_per_m;
  const double ms_err = (e.beta - 1.0) * p.slave_mass_kg;
  const double r31 = dm * (p.slave_kp_n_per_m + e.gamma * p.env_stiffness_n_per_m) + ms_err * dke;
  return dm > 0.0 && r31 > 0.0 && e.gamma * dm + ms_err > 0.0;
}

PointResult Analyse(const Plant& plant, const Estimates& e, const SweepSettings& s) {
  PointResult r;
  const double b_contact =
      s.master_damping.AlongAxis(e.alpha, plant.master_mass_kg, e.delta * plant.env_stiffness_n_per_m);
  const Loop loop = MakeLoop(s.kind, plant, e, s.master_pd, b_contact);
  r.stable = RouthHurwitz(loop.CharacteristicPolynomial()).stable;
  const Loop free = MakeLoop(s.kind, FreeSpace(plant), e, s.master_pd, s.master_damping.floor_ns_per_m);
  r.free_space_stable = RouthHurwitz(free.CharacteristicPolynomialWithOperator(plant.Zh())).stable;
  const Rational l = loop.OpenLoopBrokenAt(s.loop_break);
  r.stability_radius = StabilityRadius(l, s.omega_rad_s);
  r.margins = MarginsOf(l, s.omega_rad_s);
  r.position_error_m = AveragedTrackingError(loop.PositionTracking(), s.band_rad_s, s.position_amplitude_m);
  r.force_error_n = AveragedTrackingError(loop.ForceTracking(), s.band_rad_s, s.force_amplitude_n);
  return r;
}

Sweep RunSweep(const SweepSettings& s) {
  Sweep sweep{s, {}};
  sweep.results.resize(static_cast<std::size_t>(s.alphas.size()));
  for (Eigen::Index i = 0; i < s.alphas.size(); ++i) {
    for (Eigen::Index j = 0; j < s.betas.size(); ++j) {
      const Estimates e{s.alphas[i], s.betas[j], s.delta, s.gamma};
      sweep.results[static_cast<std::size_t>(i)].push_back(Analyse(s.plant, e, s));
    }
  }
  return sweep;
}

double Sweep::StableFraction() const {
  std::size_t stable = 0, all = 0;
  for (const auto& row : results) {
    for (const PointResult& p : row) {
      stable += p.stable ? 1 : 0;
      ++all;
    }
  }
  return all == 0 ? 0.0 : static_cast<double>(stable) / static_cast<double>(all);
}

}  // namespace rsoi::teleoperation
