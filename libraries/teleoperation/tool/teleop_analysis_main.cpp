// rsoi-teleop-analysis: the frequency-domain analysis of Yamamoto (2011) 3.3 for Controllers I and
// II on the simulated testbed's plant: stability maps (conditions 2 and 3), tracking Bode plots,
// averaged tracking errors and their difference, stability radius and margins over (alpha, beta),
// the discrete 1 kHz loop against the continuous verdicts, and DIR/summary.json.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "plots.hpp"
#include "rsoi/teleoperation/analysis.hpp"
#include "rsoi/teleoperation/discrete.hpp"

namespace {

namespace fs = std::filesystem;
namespace tp = rsoi::teleoperation;
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Options {
  fs::path out;
  double alpha_step = 0.01;
  double beta_step = 0.01;
  double gamma = 0.03;
  double delta = 0.9;
  double period_s = 0.001;
  double acceleration_filter_s = 0.005;  ///< the plugins' defaults
  /// Controller II's C'_m as the plugin runs it (model_based's defaults).
  tp::MasterDamping master_damping{2.0, 1.0};
  bool master_pd = false;  ///< Controller I's master PD (3.2.3 removes it)
  tp::Plant plant;
};

const char* Name(tp::ControllerKind k) { return k == tp::ControllerKind::kI ? "controller_1" : "controller_2"; }

json Finite(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// --- Bode figures (3.4-3.8) ------------------------------------------------------------------

enum class Vary { kAlpha, kBeta, kDelta, kGamma };
enum class Response { kPosition, kForce };

struct FigurePanel {
  std::string title;
  tp::ControllerKind kind;
  Response response;
  Vary vary;
  tp::Estimates base;
  Eigen::VectorXd values;
  double ideal;
};

std::vector<tp::plots::Curve> PanelCurves(const FigurePanel& p, const tp::Plant& plant, const Eigen::VectorXd& w,
                                          bool master_pd, std::ofstream& csv, bool dashed = false) {
  std::vector<tp::plots::Curve> curves;
  const char* names[] = {"alpha", "beta", "delta", "gamma"};
  for (double v : p.values) {
    tp::Estimates e = p.base;
    (p.vary == Vary::kAlpha   ? e.alpha
     : p.vary == Vary::kBeta  ? e.beta
     : p.vary == Vary::kDelta ? e.delta
                              : e.gamma) = v;
    const tp::Loop loop = tp::MakeLoop(p.kind, plant, e, master_pd);
    const tp::Bode b =
        tp::BodeOf(p.response == Response::kPosition ? loop.PositionTracking() : loop.ForceTracking(), w);
    char label[48];
    std::snprintf(label, sizeof label, "%s%s = %.2f", dashed ? "I: " : "", names[static_cast<int>(p.vary)], v);
    curves.push_back({label, w, b.magnitude_db, b.phase_deg, std::abs(v - p.ideal) < 1e-9, dashed});
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      csv << Name(p.kind) << ',' << (p.response == Response::kPosition ? "position" : "force") << ','
          << names[static_cast<int>(p.vary)] << ',' << v << ',' << w[i] << ',' << b.magnitude_db[i] << ','
          << b.phase_deg[i] << '\n';
    }
  }
  return curves;
}

void WriteBodeFigures(const Options& o) {
  const Eigen::VectorXd w = tp::LogFrequencies(0.1, 1e4, 400);
  std::ofstream csv(o.out / "bode.csv");
  csv << "controller,response,parameter,value,omega_rad_s,magnitude_db,phase_deg\n";
  using K = tp::ControllerKind;
  const Eigen::VectorXd a = tp::Range(0.6, 1.0, 0.1), b = tp::Range(0.6, 1.4, 0.2), g = tp::Range(0.0, 1.0, 0.2),
                        d = tp::Range(0.6, 1.0, 0.1);
  auto pair = [&](const std::string& file, const std::string& title, FigurePanel p) {
    FigurePanel q = p;
    p.kind = K::kI;
    q.kind = K::kII;
    tp::plots::WriteBode((o.out / file).string(), title, {"Controller I", "Controller II"},
                         {PanelCurves(p, o.plant, w, o.master_pd, csv), PanelCurves(q, o.plant, w, o.master_pd, csv)});
  };
  // 3.4: position tracking is the same for both controllers (C1 / S); left beta, right gamma.
  tp::plots::WriteBode((o.out / "fig3_4_position_tracking.png").string(),
                       "Position tracking X_s/X_m, Controllers I & II (Fig. 3.4)",
                       {"beta (alpha 0.9, delta 0.9, gamma 0.03)", "gamma (alpha 0.9, beta 0.95, delta 0.9)"},
                       {PanelCurves({"", K::kII, Response::kPosition, Vary::kBeta, {0.9, 1.0, 0.9, 0.03}, b, 1.0},
                                    o.plant, w, o.master_pd, csv),
                        PanelCurves({"", K::kII, Response::kPosition, Vary::kGamma, {0.9, 0.95, 0.9, 0.0}, g, 0.0},
                                    o.plant, w, o.master_pd, csv)});
  pair("fig3_5_force_tracking_alpha.png",
       "Force tracking F_e/F_h vs alpha (beta 0.95, delta 0.9, gamma 0.03; Fig. 3.5)",
       {"", K::kI, Response::kForce, Vary::kAlpha, {1.0, 0.95, 0.9, 0.03}, a, 1.0});
  pair("fig3_6_force_tracking_beta.png", "Force tracking F_e/F_h vs beta (alpha 0.9, delta 0.95, gamma 0.03; Fig. 3.6)",
       {"", K::kI, Response::kForce, Vary::kBeta, {0.9, 1.0, 0.95, 0.03}, b, 1.0});
  pair("fig3_7_force_tracking_gamma.png", "Force tracking F_e/F_h vs gamma (alpha 0.9, beta 0.95, delta 0.9; Fig. 3.7)",
       {"", K::kI, Response::kForce, Vary::kGamma, {0.9, 0.95, 0.9, 0.0}, g, 0.0});
  // 3.8: delta only enters Controller II; Controller I (dashed) is drawn once per panel.
  std::vector<std::vector<tp::plots::Curve>> panels;
  for (double gamma : {0.03, 1.0}) {
    auto curves = PanelCurves({"", K::kII, Response::kForce, Vary::kDelta, {0.9, 0.95, 1.0, gamma}, d, 1.0}, o.plant, w,
                              o.master_pd, csv);
    auto one = PanelCurves(
        {"", K::kI, Response::kForce, Vary::kDelta, {0.9, 0.95, 1.0, gamma}, Eigen::VectorXd::Constant(1, 1.0), -1.0},
        o.plant, w, o.master_pd, csv, true);
    curves.insert(curves.end(), one.begin(), one.end());
    panels.push_back(curves);
  }
  tp::plots::WriteBode((o.out / "fig3_8_force_tracking_delta.png").string(),
                       "Force tracking vs delta, Controller II solid, I dashed (alpha 0.9, beta 0.95; Fig. 3.8)",
                       {"gamma = 0.03", "gamma = 1"}, panels);
}

// --- Sweeps over (alpha, beta) ---------------------------------------------------------------

struct Variant {
  tp::MasterDamping master_damping;  ///< Controller II's C'_m (none: the text's 3.37)
  tp::LoopBreak loop_break = tp::LoopBreak::kCoupling;
  bool pure_masses = false;  ///< the dissertation's plant (no physical damping)
};

tp::Sweep Sweep(const Options& o, tp::ControllerKind kind, double delta, bool master_pd, const Variant& v = {}) {
  tp::SweepSettings s;
  s.master_pd = master_pd;
  s.master_damping = v.master_damping;
  s.loop_break = v.loop_break;
  s.kind = kind;
  s.plant = v.pure_masses ? tp::PureMasses(o.plant) : o.plant;
  s.delta = delta;
  s.gamma = o.gamma;
  s.alphas = tp::Range(0.6, 1.0, o.alpha_step);
  s.betas = tp::Range(0.6, 1.4, o.beta_step);
  return tp::RunSweep(s);
}

template <class F>
Eigen::MatrixXd Field(const tp::Sweep& s, F f, bool only_stable = true) {
  Eigen::MatrixXd m(s.settings.alphas.size(), s.settings.betas.size());
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      const tp::PointResult& p = s.results[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      m(i, j) = only_stable && !p.stable ? kNaN : f(p);
    }
  }
  return m;
}

void WriteSweepCsv(const fs::path& path, const tp::Sweep& s) {
  std::ofstream csv(path);
  csv << "alpha,beta,stable,free_space_stable,stability_radius,gain_margin,phase_margin_deg,position_error_m,"
         "force_error_n\n";
  for (Eigen::Index i = 0; i < s.settings.alphas.size(); ++i) {
    for (Eigen::Index j = 0; j < s.settings.betas.size(); ++j) {
      const tp::PointResult& p = s.results[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      csv << s.settings.alphas[i] << ',' << s.settings.betas[j] << ',' << p.stable << ',' << p.free_space_stable << ','
          << p.stability_radius << ',' << p.margins.gain_margin << ',' << p.margins.phase_margin_deg << ','
          << p.position_error_m << ',' << p.force_error_n << '\n';
    }
  }
}

json SummaryOf(const tp::Sweep& s) {
  double rmin = std::numeric_limits<double>::infinity(), rmax = -rmin, gm = rmin, pm = rmin;
  double position_error = 0.0, force_error = 0.0;
  std::size_t stable = 0, free = 0, all = 0;
  for (const auto& row : s.results) {
    for (const tp::PointResult& p : row) {
      ++all;
      free += p.free_space_stable ? 1 : 0;
      if (!p.stable) continue;
      ++stable;
      position_error += p.position_error_m;
      force_error += p.force_error_n;
      rmin = std::min(rmin, p.stability_radius);
      rmax = std::max(rmax, p.stability_radius);
      gm = std::min(gm, p.margins.gain_margin);
      pm = std::min(pm, p.margins.phase_margin_deg);
    }
  }
  const bool any = stable > 0;
  // The radius where the master mass is underestimated (alpha < 1) and where it is exact.
  double below_min = std::numeric_limits<double>::infinity(), below_max = -below_min, at_min = below_min,
         at_max = -below_min;
  for (std::size_t i = 0; i < s.results.size(); ++i) {
    const bool exact = std::abs(s.settings.alphas[static_cast<Eigen::Index>(i)] - 1.0) < 1e-9;
    for (const tp::PointResult& p : s.results[i]) {
      if (!p.stable) continue;
      (exact ? at_min : below_min) = std::min(exact ? at_min : below_min, p.stability_radius);
      (exact ? at_max : below_max) = std::max(exact ? at_max : below_max, p.stability_radius);
    }
  }
  return {{"stability_radius_min", any ? Finite(rmin) : json(nullptr)},
          {"stability_radius_alpha_below_1", {{"min", Finite(below_min)}, {"max", Finite(below_max)}}},
          {"stability_radius_alpha_1", {{"min", Finite(at_min)}, {"max", Finite(at_max)}}},
          {"stability_radius_max", any ? Finite(rmax) : json(nullptr)},
          {"stable_fraction", static_cast<double>(stable) / static_cast<double>(all)},
          {"free_space_stable_fraction", static_cast<double>(free) / static_cast<double>(all)},
          {"gain_margin_min", any ? Finite(gm) : json(nullptr)},
          {"gain_margin_min_db", any && std::isfinite(gm) ? json(20.0 * std::log10(gm)) : json(nullptr)},
          {"phase_margin_min_deg", any ? Finite(pm) : json(nullptr)},
          {"position_error_mean_m", any ? json(position_error / static_cast<double>(stable)) : json(nullptr)},
          {"force_error_mean_n", any ? json(force_error / static_cast<double>(stable)) : json(nullptr)},
          {"grid_points", all},
          {"stable_points", stable},
          {"delta", s.settings.kind == tp::ControllerKind::kII ? json(s.settings.delta) : json(nullptr)},
          {"gamma", s.settings.gamma}};
}

// Figure 3.11: Controller II minus Controller I, as delta of Controller II varies.
json WriteDifferences(const Options& o, const tp::Sweep& one) {
  std::ofstream csv(o.out / "tracking_error_difference.csv");
  csv << "delta,mean_position_difference_m,mean_force_difference_n,points_both_stable\n";
  json rows = json::array();
  for (double delta : {0.8, 0.85, 0.9, 0.95, 1.0}) {
    const tp::Sweep two = Sweep(o, tp::ControllerKind::kII, delta, false);
    double dp = 0.0, df = 0.0;
    int n = 0;
    Eigen::MatrixXd pos = Eigen::MatrixXd::Constant(one.settings.alphas.size(), one.settings.betas.size(), kNaN),
                    force = pos;
    for (std::size_t i = 0; i < one.results.size(); ++i) {
      for (std::size_t j = 0; j < one.results[i].size(); ++j) {
        const tp::PointResult &p1 = one.results[i][j], &p2 = two.results[i][j];
        if (!p1.stable || !p2.stable) continue;
        pos(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = p2.position_error_m - p1.position_error_m;
        force(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = p2.force_error_n - p1.force_error_n;
        dp += p2.position_error_m - p1.position_error_m;
        df += p2.force_error_n - p1.force_error_n;
        ++n;
      }
    }
    csv << delta << ',' << (n ? dp / n : kNaN) << ',' << (n ? df / n : kNaN) << ',' << n << '\n';
    rows.push_back({{"delta", delta},
                    {"mean_position_difference_m", n ? json(dp / n) : json(nullptr)},
                    {"mean_force_difference_n", n ? json(df / n) : json(nullptr)},
                    {"points_both_stable", n}});
    if (std::abs(delta - o.delta) < 1e-9) {
      tp::plots::WriteMaps((o.out / "fig3_11_tracking_error_difference.png").string(),
                           {{"position error II - I (m), delta 0.9", one.settings.alphas, one.settings.betas, pos},
                            {"force error II - I (N), delta 0.9", one.settings.alphas, one.settings.betas, force}});
    }
  }
  return rows;
}

// The discrete 1 kHz loop (TeleopLaw as the plugins run it + sim_arm's integrator) against the
// continuous verdicts: operator off (condition 3) and with the operator's hand (condition 4).
json DiscreteCheck(const Options& o, tp::ControllerKind kind) {
  json out;
  for (bool hand : {false, true}) {
    int agree = 0, agree_text = 0, discrete_stable = 0, continuous_stable = 0, n = 0;
    double rho_max = 0.0;
    json disagreements = json::array();
    for (double alpha : tp::Range(0.6, 1.0, 0.05)) {
      for (double beta : tp::Range(0.6, 1.4, 0.1)) {
        const tp::Estimates e{alpha, beta, o.delta, o.gamma};
        // The continuous loop of the same controller: Controller II with the plugin's C'_m.
        const bool two = kind == tp::ControllerKind::kII;
        const tp::MasterDamping damping = two ? o.master_damping : tp::MasterDamping{};
        const double b = damping.AlongAxis(alpha, o.plant.master_mass_kg, o.delta * o.plant.env_stiffness_n_per_m);
        auto verdict = [&](const tp::Loop& loop) {
          return tp::RouthHurwitz(hand ? loop.CharacteristicPolynomialWithOperator(o.plant.Zh())
                                       : loop.CharacteristicPolynomial())
              .stable;
        };
        const bool continuous = verdict(tp::MakeLoop(kind, o.plant, e, o.master_pd, b));
        const bool text = verdict(tp::MakeLoop(kind, o.plant, e, o.master_pd));
        const tp::LawSettings law{kind, o.plant, alpha, beta, o.gamma, o.master_pd, o.acceleration_filter_s, damping};
        const double rho = tp::SpectralRadius(tp::DiscreteLoopPoles(law, o.plant, o.delta, o.period_s, hand));
        rho_max = std::max(rho_max, rho);
        agree_text += (rho < 1.0) == text ? 1 : 0;
        ++n;
        continuous_stable += continuous ? 1 : 0;
        discrete_stable += rho < 1.0 ? 1 : 0;
        if ((rho < 1.0) == continuous) {
          ++agree;
        } else if (disagreements.size() < 10) {
          disagreements.push_back(
              {{"alpha", alpha}, {"beta", beta}, {"continuous_stable", continuous}, {"spectral_radius", rho}});
        }
      }
    }
    out[hand ? "hand_on_master" : "operator_off"] = {
        {"points", n},
        {"agreement", static_cast<double>(agree) / n},
        {"spectral_radius_max", rho_max},
        {"continuous_stable_fraction", static_cast<double>(continuous_stable) / n},
        {"discrete_stable_fraction", static_cast<double>(discrete_stable) / n},
        {"first_disagreements", disagreements}};
    // Controller II's continuous verdict above includes C'_m; this one is the text's 3.37 alone.
    if (kind == tp::ControllerKind::kII) {
      out[hand ? "hand_on_master" : "operator_off"]["agreement_with_eq_3_37"] = static_cast<double>(agree_text) / n;
    }
  }
  return out;
}

// Condition 2 as the dissertation states it: poles of the transmitted admittance at s = 0.
json FreeSpacePoles(const tp::Plant& plant) {
  const tp::Estimates e{0.9, 0.95, 0.9, 0.03};
  const tp::Rational y = tp::ControllerI(tp::FreeSpace(plant), e, false).Admittance();
  int at_origin = 0;
  for (const auto& r : y.den.Roots()) at_origin += std::abs(r) < 1e-6 ? 1 : 0;
  return {{"poles_at_origin", at_origin},
          {"numerator_at_origin", y.num[0]},
          {"bibo_stable", tp::RouthHurwitz(y.den).stable},
          {"master_damping_ns_per_m", plant.master_damping_ns_per_m}};
}

// Why the text's Controller II cannot have a stability radius of 1 for alpha < 1: the radius at
// every loop break of Figure 3.3, the closed loop's least damped mode, and the text's own Routh
// table (3.45) on the text's plant (pure masses).
json WhyNotRadiusOne(const Options& o) {
  json breaks = json::object();
  const std::pair<const char*, tp::LoopBreak> all[] = {{"coupling", tp::LoopBreak::kCoupling},
                                                       {"master_input", tp::LoopBreak::kMasterInput},
                                                       {"slave_input", tp::LoopBreak::kSlaveInput},
                                                       {"force_channel", tp::LoopBreak::kForceChannel},
                                                       {"position_channel", tp::LoopBreak::kPositionChannel}};
  for (const auto& [name, where] : all) {
    Variant v;
    v.loop_break = where;
    const json sum = SummaryOf(Sweep(o, tp::ControllerKind::kII, o.delta, false, v));
    breaks[name] = {{"alpha_below_1", sum.at("stability_radius_alpha_below_1")},
                    {"alpha_1", sum.at("stability_radius_alpha_1")}};
  }
  json modes = json::object();
  for (bool pure : {false, true}) {
    const tp::Plant plant = pure ? tp::PureMasses(o.plant) : o.plant;
    double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin, wmin = zmin, wmax = 0.0;
    int eq345_agree = 0, n = 0, stable = 0;
    for (double alpha : tp::Range(0.6, 0.99, o.alpha_step)) {
      for (double beta : tp::Range(0.6, 1.4, o.beta_step)) {
        const tp::Estimates e{alpha, beta, o.delta, o.gamma};
        const tp::Polynomial d = tp::ControllerII(plant, e).CharacteristicPolynomial();
        const bool routh = tp::RouthHurwitz(d).stable;
        ++n;
        stable += routh ? 1 : 0;
        eq345_agree += routh == tp::ControllerIIStableByEq345(plant, e) ? 1 : 0;
        if (!routh) continue;
        const tp::Mode m = tp::LightestMode(d);
        zmin = std::min(zmin, m.damping_ratio);
        zmax = std::max(zmax, m.damping_ratio);
        wmin = std::min(wmin, m.frequency_rad_s);
        wmax = std::max(wmax, m.frequency_rad_s);
      }
    }
    json entry = {{"points_alpha_below_1", n},
                  {"stable_fraction_alpha_below_1", static_cast<double>(stable) / n},
                  {"lightest_mode_damping_ratio", {{"min", Finite(zmin)}, {"max", Finite(zmax)}}},
                  {"lightest_mode_rad_s", {{"min", Finite(wmin)}, {"max", wmax}}}};
    if (pure) entry["routh_agrees_with_eq_3_45_closed_form"] = static_cast<double>(eq345_agree) / n;
    modes[pure ? "pure_masses" : "sim_arm_damping"] = entry;
  }
  return {{"loop_breaks", breaks}, {"closed_loop", modes}};
}

void WriteMapFigures(const Options& o, const tp::Sweep& one, const tp::Sweep& two, const tp::Sweep& damped) {
  auto stable = [](const tp::PointResult& p) { return p.stable ? 1.0 : kNaN; };
  auto free = [](const tp::PointResult& p) { return p.free_space_stable ? 1.0 : kNaN; };
  const Eigen::VectorXd& a = one.settings.alphas;
  const Eigen::VectorXd& b = one.settings.betas;
  tp::plots::WriteMaps((o.out / "stability_maps.png").string(),
                       {{"I, contact, operator off (cond. 3)", a, b, Field(one, stable, false), true},
                        {"II, contact, delta 0.9 (cond. 3)", a, b, Field(two, stable, false), true},
                        {"I, free space, hand on (cond. 2)", a, b, Field(one, free, false), true},
                        {"II, free space, hand on (cond. 2)", a, b, Field(two, free, false), true}});
  auto pos = [](const tp::PointResult& p) { return p.position_error_m; };
  auto force = [](const tp::PointResult& p) { return p.force_error_n; };
  tp::plots::WriteMaps((o.out / "fig3_9_3_10_tracking_errors.png").string(),
                       {{"I position error (m)", a, b, Field(one, pos)},
                        {"II position error (m)", a, b, Field(two, pos)},
                        {"I force error (N)", a, b, Field(one, force)},
                        {"II force error (N)", a, b, Field(two, force)}});
  auto radius = [](const tp::PointResult& p) { return p.stability_radius; };
  tp::plots::WriteMaps((o.out / "fig3_13_stability_radius.png").string(),
                       {{"I stability radius", a, b, Field(one, radius)},
                        {"II (3.37) stability radius", a, b, Field(two, radius)},
                        {"II with C'_m (plugin) radius", a, b, Field(damped, radius)}});
  auto gm = [](const tp::PointResult& p) { return 20.0 * std::log10(p.margins.gain_margin); };
  auto pm = [](const tp::PointResult& p) { return p.margins.phase_margin_deg; };
  tp::plots::WriteMaps((o.out / "fig3_14_margins_controller_1.png").string(),
                       {{"I gain margin (dB)", a, b, Field(one, gm)}, {"I phase margin (deg)", a, b, Field(one, pm)}});
  tp::plots::WriteMaps(
      (o.out / "fig3_14_margins_controller_2.png").string(),
      {{"II gain margin (dB)", a, b, Field(two, gm)}, {"II phase margin (deg)", a, b, Field(two, pm)}});
  tp::plots::WriteMaps((o.out / "fig3_14_margins_controller_2_with_master_damping.png").string(),
                       {{"II with C'_m gain margin (dB)", a, b, Field(damped, gm)},
                        {"II with C'_m phase margin (deg)", a, b, Field(damped, pm)}});
}

json PlantJson(const tp::Plant& p) {
  return {{"master_mass_kg", p.master_mass_kg},
          {"master_damping_ns_per_m", p.master_damping_ns_per_m},
          {"slave_mass_kg", p.slave_mass_kg},
          {"slave_damping_ns_per_m", p.slave_damping_ns_per_m},
          {"master_pd", {p.master_kp_n_per_m, p.master_kd_ns_per_m}},
          {"slave_pd", {p.slave_kp_n_per_m, p.slave_kd_ns_per_m}},
          {"env_stiffness_n_per_m", p.env_stiffness_n_per_m},
          {"env_damping_ns_per_m", p.env_damping_ns_per_m},
          {"hand", {p.hand_stiffness_n_per_m, p.hand_damping_ns_per_m}}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Stability and transparency analysis of teleoperation Controllers I and II (Yamamoto 2011, 3.3)"};
  Options o;
  app.add_option("--out", o.out, "Output directory (CSV, PNG, summary.json)")->required();
  app.add_option("--alpha-step", o.alpha_step, "Grid step of alpha in [0.6, 1.0]")->check(CLI::Range(0.001, 0.4));
  app.add_option("--beta-step", o.beta_step, "Grid step of beta in [0.6, 1.4]")->check(CLI::Range(0.001, 0.8));
  app.add_option("--gamma", o.gamma, "Slave force gain for the maps (0: environment force fully cancelled)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--controller-1-master-pd", o.master_pd,
               "Keep Controller I's master PD C_m in the maps and Bode plots (3.2.3 removes it; default off)");
  app.add_option("--env-stiffness", o.plant.env_stiffness_n_per_m, "k_e (N/m)")->check(CLI::PositiveNumber);
  app.add_option(
         "--controller-2-damping-floor", o.master_damping.floor_ns_per_m,
         "Controller II's master damping on every axis, b_0 (N s/m; model_based's added_master_damping_ns_per_m)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--controller-2-damping-ratio", o.master_damping.damping_ratio,
                 "zeta of Controller II's master damping along the axis, 2 zeta sqrt(alpha M_m Khat_e) "
                 "(model_based's master_damping_ratio)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  const auto start = std::chrono::steady_clock::now();
  try {
    fs::create_directories(o.out);
    WriteBodeFigures(o);
    json summary;
    const auto grid_start = std::chrono::steady_clock::now();
    const tp::Sweep one = Sweep(o, tp::ControllerKind::kI, o.delta, o.master_pd);
    const tp::Sweep two = Sweep(o, tp::ControllerKind::kII, o.delta, false);
    const auto grid_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - grid_start).count();
    const tp::Sweep one_other = Sweep(o, tp::ControllerKind::kI, o.delta, !o.master_pd);
    const tp::Sweep damped = Sweep(o, tp::ControllerKind::kII, o.delta, false, {o.master_damping});
    const tp::Sweep two_pure = Sweep(o, tp::ControllerKind::kII, o.delta, false, {.pure_masses = true});
    WriteSweepCsv(o.out / "sweep_controller_1.csv", one);
    WriteSweepCsv(o.out / "sweep_controller_2.csv", two);
    WriteSweepCsv(o.out / "sweep_controller_2_with_master_damping.csv", damped);
    WriteMapFigures(o, one, two, damped);
    summary["controller_1"] = SummaryOf(one);
    summary["controller_1"]["master_pd"] = o.master_pd;
    summary["controller_2"] = SummaryOf(two);
    summary["controller_2"]["controller"] = "eq. 3.37 (C_m = Zhat_e - Zhat_m, no master damping)";
    summary["controller_2_with_master_damping"] = SummaryOf(damped);
    summary["controller_2_with_master_damping"]["controller"] =
        "eq. 3.37 plus C'_m = b s on the master (model_based's law)";
    summary["controller_2_with_master_damping"]["master_damping"] = {
        {"floor_ns_per_m", o.master_damping.floor_ns_per_m}, {"damping_ratio", o.master_damping.damping_ratio}};
    summary["controller_2_pure_masses"] = SummaryOf(two_pure);
    summary["controller_2_pure_masses"]["controller"] = "eq. 3.37 on the text's plant Z = M s^2 (eq. 3.45)";
    summary["controller_2_why_not_radius_1"] = WhyNotRadiusOne(o);
    summary[o.master_pd ? "controller_1_without_master_pd" : "controller_1_with_master_pd"] = SummaryOf(one_other);
    WriteSweepCsv(
        o.out / (o.master_pd ? "sweep_controller_1_without_master_pd.csv" : "sweep_controller_1_with_master_pd.csv"),
        one_other);
    summary["tracking_error_difference"] = WriteDifferences(o, one);
    tp::Plant pure = o.plant;
    pure.master_damping_ns_per_m = pure.slave_damping_ns_per_m = 0.0;
    summary["controller_1_free_space_without_master_pd"] = {{"pure_masses", FreeSpacePoles(pure)},
                                                            {"sim_arm_damping", FreeSpacePoles(o.plant)}};
    summary["discrete_check"] = {
        {"period_s", o.period_s},
        {"acceleration_filter_s", o.acceleration_filter_s},
        {"controller_2_master_damping",
         {{"floor_ns_per_m", o.master_damping.floor_ns_per_m}, {"damping_ratio", o.master_damping.damping_ratio}}},
        {"grid", "alpha 0.6:0.05:1.0, beta 0.6:0.1:1.4"},
        {"controller_1", DiscreteCheck(o, tp::ControllerKind::kI)},
        {"controller_2", DiscreteCheck(o, tp::ControllerKind::kII)}};
    summary["plant"] = PlantJson(o.plant);
    summary["grid"] = {{"alpha", {0.6, 1.0, o.alpha_step}}, {"beta", {0.6, 1.4, o.beta_step}}};
    summary["grid_seconds"] = grid_time;  // the two full grids, Controllers I and II
    summary["total_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::ofstream(o.out / "summary.json") << summary.dump(2) << '\n';
    std::cout << summary.dump(2) << '\n';
  } catch (const std::exception& e) {
    std::cerr << "rsoi-teleop-analysis: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
