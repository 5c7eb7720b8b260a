#include "rsoi/tissue/models.hpp"

#include <cmath>
#include <stdexcept>

namespace rsoi::tissue {
namespace {

// {name, length power, time power, plus_n, dimensionless}
constexpr ParameterInfo kA0{"a0", 0, 0, false, false};
constexpr std::array<ParameterInfo, 3> kKv{{kA0, {"k", 1, 0, false, false}, {"b", 1, 1, false, false}}};
constexpr std::array<ParameterInfo, 4> kMds{
    {kA0, {"k", 1, 0, false, false}, {"b", 1, 1, false, false}, {"m", 1, 2, false, false}}};
constexpr std::array<ParameterInfo, 3> kP2{{kA0, {"a1", 1, 0, false, false}, {"a2", 2, 0, false, false}}};
constexpr std::array<ParameterInfo, 4> kP3{
    {kA0, {"a1", 1, 0, false, false}, {"a2", 2, 0, false, false}, {"a3", 3, 0, false, false}}};
constexpr std::array<ParameterInfo, 5> kP4{{kA0,
                                            {"a1", 1, 0, false, false},
                                            {"a2", 2, 0, false, false},
                                            {"a3", 3, 0, false, false},
                                            {"a4", 4, 0, false, false}}};
constexpr std::array<ParameterInfo, 4> kP2d{
    {kA0, {"a1", 1, 0, false, false}, {"a2", 2, 0, false, false}, {"b", 1, 1, false, false}}};
constexpr std::array<ParameterInfo, 4> kHc{
    {kA0, {"k", 0, 0, true, false}, {"lambda", 1, 1, true, false}, {"n", 0, 0, false, true}}};

constexpr std::array<ModelInfo, 7> kModels{{
    {ModelId::kKelvinVoigt, 1, "kelvin_voigt", "Kelvin-Voigt", "f = a0 + k x + b xdot", kKv, true},
    {ModelId::kMassDamperSpring, 2, "mass_damper_spring", "mass-damper-spring", "f = a0 + k x + b xdot + m xddot", kMds,
     true},
    {ModelId::kPolynomial2, 3, "polynomial2", "2nd-order polynomial", "f = a0 + a1 x + a2 x^2", kP2, true},
    {ModelId::kPolynomial3, 4, "polynomial3", "3rd-order polynomial", "f = a0 + a1 x + a2 x^2 + a3 x^3", kP3, true},
    {ModelId::kPolynomial4, 5, "polynomial4", "4th-order polynomial", "f = a0 + a1 x + a2 x^2 + a3 x^3 + a4 x^4", kP4,
     true},
    {ModelId::kPolynomial2Damping, 6, "polynomial2_damping", "2nd-order polynomial + damping",
     "f = a0 + a1 x + a2 x^2 + b xdot", kP2d, true},
    {ModelId::kHuntCrossley, 7, "hunt_crossley", "Hunt-Crossley", "f = a0 + k x^n + lambda x^n xdot", kHc, false},
}};

}  // namespace

double LengthUnit(Units units) { return units == Units::kSI ? 1.0 : 0.01; }

const ModelInfo& Info(ModelId id) {
  const int i = static_cast<int>(id) - 1;
  if (i < 0 || i >= static_cast<int>(kModels.size())) throw std::invalid_argument("unknown tissue model id");
  return kModels[static_cast<std::size_t>(i)];
}

ModelId ModelFromKey(std::string_view key) {
  std::string valid;
  for (const ModelInfo& m : kModels) {
    if (key == m.key || key == std::to_string(m.number)) return m.id;
    valid += (valid.empty() ? "" : ", ") + std::string(m.key);
  }
  throw std::invalid_argument("unknown tissue model \"" + std::string(key) + "\"; expected one of " + valid +
                              " (or the number 1-7)");
}

std::string ParameterUnit(ModelId model, std::size_t index, Units units) {
  const ParameterInfo& p = Info(model).parameters[index];
  if (p.dimensionless) return "1";
  std::string u = "N";
  if (p.time_power == 1) u += " s";
  if (p.time_power > 1) u += " s^" + std::to_string(p.time_power);
  const std::string length = units == Units::kSI ? "m" : "cm";
  if (p.plus_n) {
    u += "/" + length + (p.length_power == 0 ? "^n" : "^(n+" + std::to_string(p.length_power) + ")");
  } else if (p.length_power == 1) {
    u += "/" + length;
  } else if (p.length_power > 1) {
    u += "/" + length + "^" + std::to_string(p.length_power);
  }
  return u;
}

Eigen::VectorXd ConvertParameters(ModelId model, const Eigen::VectorXd& theta, Units from, Units to) {
  const ModelInfo& info = Info(model);
  if (static_cast<std::size_t>(theta.size()) != info.parameters.size()) {
    throw std::invalid_argument(std::string(info.key) + ": expected " + std::to_string(info.parameters.size()) +
                                " parameters, got " + std::to_string(theta.size()));
  }
  const double ratio = LengthUnit(to) / LengthUnit(from);
  const double n = model == ModelId::kHuntCrossley ? theta(3) : 0.0;
  Eigen::VectorXd out = theta;
  for (std::size_t j = 0; j < info.parameters.size(); ++j) {
    const ParameterInfo& p = info.parameters[j];
    const double power = p.length_power + (p.plus_n ? n : 0.0);
    out(static_cast<Eigen::Index>(j)) *= std::pow(ratio, power);
  }
  return out;
}

void Regressors(ModelId model, const Sample& s, Units units, Eigen::Ref<Eigen::VectorXd> phi) {
  const double l = LengthUnit(units);
  const double x = s.x / l;
  const double v = s.xdot / l;
  const double a = s.xddot / l;
  switch (model) {
    case ModelId::kKelvinVoigt:
      phi << 1.0, x, v;
      return;
    case ModelId::kMassDamperSpring:
      phi << 1.0, x, v, a;
      return;
    case ModelId::kPolynomial2:
      phi << 1.0, x, x * x;
      return;
    case ModelId::kPolynomial3:
      phi << 1.0, x, x * x, x * x * x;
      return;
    case ModelId::kPolynomial4:
      phi << 1.0, x, x * x, x * x * x, x * x * x * x;
      return;
    case ModelId::kPolynomial2Damping:
      phi << 1.0, x, x * x, v;
      return;
    case ModelId::kHuntCrossley:
      break;
  }
  throw std::invalid_argument("Regressors: Hunt-Crossley is not linear in its parameters");
}

double Force(ModelId model, const Eigen::VectorXd& theta, const Sample& s) {
  if (model == ModelId::kHuntCrossley) {
    const double xn = s.x > 0.0 ? std::pow(s.x, theta(3)) : 0.0;
    return theta(0) + (theta(1) + theta(2) * s.xdot) * xn;
  }
  Eigen::VectorXd phi(theta.size());
  Regressors(model, s, Units::kSI, phi);
  return phi.dot(theta);
}

double StiffnessIndex(const Eigen::VectorXd& hunt_crossley_theta, double x_c) {
  return hunt_crossley_theta(1) * std::pow(x_c, hunt_crossley_theta(3));
}

}  // namespace rsoi::tissue
