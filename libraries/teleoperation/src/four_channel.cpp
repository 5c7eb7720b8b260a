#include "rsoi/teleoperation/four_channel.hpp"

namespace rsoi::teleoperation {

namespace {
const Polynomial kOne = Polynomial::Constant(1.0);
// S = Z_s + C_s + (1 + C5) Z_e: the slave's closed-loop impedance against its command.
Polynomial SlaveImpedance(const Loop& l) { return l.zs + l.cs + (kOne + l.c5) * l.ze; }
// The coupling from the slave position back to the master force: C2 Z_e + C4.
Polynomial Coupling(const Loop& l) { return l.c2 * l.ze + l.c4; }
Polynomial AdmittanceNumerator(const Loop& l) { return (kOne + l.c6) * SlaveImpedance(l) - Coupling(l) * l.c3; }
}  // namespace

Polynomial Loop::CharacteristicPolynomial() const { return (zm + cm) * SlaveImpedance(*this) + Coupling(*this) * c1; }

Rational Loop::Admittance() const { return {AdmittanceNumerator(*this), CharacteristicPolynomial()}; }

Polynomial Loop::CharacteristicPolynomialWithOperator(const Polynomial& zh) const {
  return CharacteristicPolynomial() + zh * AdmittanceNumerator(*this);
}

Rational Loop::PositionTracking() const {
  // X_e = (C1 X_h + C3 F_h) / S with F_h = X_h D / N.
  const Polynomial n = AdmittanceNumerator(*this);
  return {c1 * n + c3 * CharacteristicPolynomial(), SlaveImpedance(*this) * n};
}

Rational Loop::ForceTracking() const {
  // F_e = Z_e X_e = Z_e (C1 X_h + C3 F_h) / S with X_h = F_h N / D.
  return {ze * (c1 * AdmittanceNumerator(*this) + c3 * CharacteristicPolynomial()),
          SlaveImpedance(*this) * CharacteristicPolynomial()};
}

Rational Loop::OpenLoop() const { return {Coupling(*this) * c1, (zm + cm) * SlaveImpedance(*this)}; }

Rational Loop::OpenLoopBrokenAt(LoopBreak where) const {
  const Polynomial zcm = zm + cm, s = SlaveImpedance(*this);
  Polynomial p;
  switch (where) {
    case LoopBreak::kCoupling:
      return OpenLoop();
    case LoopBreak::kMasterInput:
      p = zm * s;
      break;
    case LoopBreak::kSlaveInput:
      p = zcm * (zs + ze);
      break;
    case LoopBreak::kForceChannel:
      p = zcm * s + c4 * c1;
      break;
    case LoopBreak::kPositionChannel:
      p = zcm * s + c2 * ze * c1;
      break;
  }
  return {CharacteristicPolynomial() - p, p};
}

Plant FreeSpace(Plant plant) {
  plant.env_stiffness_n_per_m = 0.0;
  plant.env_damping_ns_per_m = 0.0;
  return plant;
}

Loop ControllerI(const Plant& plant, const Estimates& e, bool master_pd) {
  Loop l;
  l.zm = plant.Zm();
  l.zs = plant.Zs();
  l.ze = plant.Ze();
  l.cm = master_pd ? plant.Cm() : Polynomial();
  l.cs = plant.Cs();
  l.c1 = e.beta * l.zs + l.cs;
  l.c2 = kOne;
  l.c3 = Polynomial();
  l.c4 = -(e.alpha * l.zm + l.cm);
  l.c5 = Polynomial::Constant(e.gamma - 1.0);
  l.c6 = Polynomial();
  return l;
}

Loop ControllerII(const Plant& plant, const Estimates& e, double master_damping_ns_per_m) {
  Loop l;
  l.zm = plant.Zm();
  l.zs = plant.Zs();
  l.ze = plant.Ze();
  const Polynomial ze_hat = e.delta * l.ze;
  l.cm = ze_hat - e.alpha * l.zm + Polynomial({0.0, master_damping_ns_per_m});
  l.cs = plant.Cs();
  l.c1 = e.beta * l.zs + l.cs;
  l.c2 = kOne;
  l.c3 = Polynomial();
  l.c4 = -ze_hat;
  l.c5 = Polynomial::Constant(e.gamma - 1.0);
  l.c6 = Polynomial();
  return l;
}

Loop MakeLoop(ControllerKind kind, const Plant& plant, const Estimates& e, bool master_pd,
              double controller_2_master_damping_ns_per_m) {
  return kind == ControllerKind::kI ? ControllerI(plant, e, master_pd)
                                    : ControllerII(plant, e, controller_2_master_damping_ns_per_m);
}

}  // namespace rsoi::teleoperation
