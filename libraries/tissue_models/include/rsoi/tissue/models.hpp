#pragma once
/// @file
/// The seven tissue models of Yamamoto (2011), Table 2.1: the interaction force f between a tool
/// and tissue as a function of the indentation x (into the tissue from the contact point), its
/// rate xdot and acceleration xddot, and the unknown parameters theta.
///
///   1 Kelvin-Voigt                 f = a0 + k x + b xdot
///   2 mass-damper-spring           f = a0 + k x + b xdot + m xddot
///   3 polynomial, 2nd order        f = a0 + a1 x + a2 x^2
///   4 polynomial, 3rd order        f = a0 + a1 x + a2 x^2 + a3 x^3
///   5 polynomial, 4th order        f = a0 + a1 x + a2 x^2 + a3 x^3 + a4 x^4
///   6 2nd-order polynomial + damping  f = a0 + a1 x + a2 x^2 + b xdot
///   7 Hunt-Crossley                f = a0 + k x^n + lambda x^n xdot
///
/// Parameters are held in SI (N, m, s). The dissertation reports them in newtons and
/// centimetres (2.3: "the units of force and position are Newton and centimeter");
/// ConvertParameters maps between the two. A parameter multiplying x^p xdot^q xddot^r has the
/// length power p + q + r, so theta_cm = theta_SI * 0.01^(p+q+r); for Hunt-Crossley the power of
/// k is n and of lambda n + 1 (a0 and n are unchanged).

#include <array>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace rsoi::tissue {

enum class ModelId {
  kKelvinVoigt = 1,
  kMassDamperSpring = 2,
  kPolynomial2 = 3,
  kPolynomial3 = 4,
  kPolynomial4 = 5,
  kPolynomial2Damping = 6,
  kHuntCrossley = 7,
};
inline constexpr std::array<ModelId, 7> kAllModels = {
    ModelId::kKelvinVoigt, ModelId::kMassDamperSpring,   ModelId::kPolynomial2, ModelId::kPolynomial3,
    ModelId::kPolynomial4, ModelId::kPolynomial2Damping, ModelId::kHuntCrossley};

/// One sample of a palpation: SI, x and xdot along the palpation direction (into the tissue),
/// f the force the tissue applies to the tool along the same axis (positive: pushing back).
struct Sample {
  double x = 0.0;      ///< m
  double xdot = 0.0;   ///< m/s
  double xddot = 0.0;  ///< m/s^2
  double f = 0.0;      ///< N
};

/// The unit system of parameter values: SI (N, m, s) or the dissertation's (N, cm, s).
enum class Units { kSI, kDissertation };

/// Metres per length unit: 1 (SI) or 0.01 (cm).
double LengthUnit(Units units);

struct ParameterInfo {
  std::string_view name;  ///< "a0", "k", "lambda", "n", "b", "m", "a1", ...
  int length_power;       ///< p + q + r of the regressor (plus n for Hunt-Crossley's k, n + 1 for lambda)
  int time_power;         ///< q + 2 r: the parameter's unit has s^time_power
  bool plus_n;            ///< the length power also includes the exponent n (Hunt-Crossley)
  bool dimensionless;     ///< n
};

/// Static description of a model.
struct ModelInfo {
  ModelId id;
  int number;             ///< 1..7, Table 2.1
  std::string_view key;   ///< "kelvin_voigt", "mass_damper_spring", "polynomial2", ..., "hunt_crossley"
  std::string_view name;  ///< "Kelvin-Voigt", ...
  std::string_view equation;
  std::span<const ParameterInfo> parameters;
  bool linear;  ///< linear in its parameters (models 1-6)
};

const ModelInfo& Info(ModelId id);
/// The model with this key or number ("hunt_crossley" or "7"); throws std::invalid_argument
/// listing the valid keys.
ModelId ModelFromKey(std::string_view key);

/// Unit of parameter `index` of `model` in `units`, e.g. "N/m", "N s/m", "N/cm^n", "N s/cm^(n+1)".
std::string ParameterUnit(ModelId model, std::size_t index, Units units);

/// Convert a parameter vector between unit systems (see the file comment).
Eigen::VectorXd ConvertParameters(ModelId model, const Eigen::VectorXd& theta, Units from, Units to);

/// The regressor row phi(x, xdot, xddot) of a linear model (f = phi . theta), in `units`
/// (lengths divided by LengthUnit(units)). Throws std::invalid_argument for Hunt-Crossley.
void Regressors(ModelId model, const Sample& s, Units units, Eigen::Ref<Eigen::VectorXd> phi);

/// The model's force for parameters `theta` (SI). Hunt-Crossley takes x^n = 0 for x <= 0 (no
/// indentation, no elastic force), so it is defined for every finite sample.
double Force(ModelId model, const Eigen::VectorXd& theta, const Sample& s);

/// The stiffness index K = k x_c^n of Hunt-Crossley parameters (SI) at the indentation depth
/// x_c (m), 2.3.2: the quasi-static elastic force at x_c, in N (the same in every unit system).
double StiffnessIndex(const Eigen::VectorXd& hunt_crossley_theta, double x_c);

}  // namespace rsoi::tissue
