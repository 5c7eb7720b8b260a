#pragma once
/// @file
/// The general four-channel bilateral teleoperator (Lawrence 1993) with local force controllers
/// (Hashtrudi-Zaad and Salcudean 2001), one axis, impedances in the position domain (force per
/// position, Laplace variable s), as in Yamamoto (2011) 3.2 where X_m, X_s replace V_h, V_e:
///
///     Z_m X_h = (1 + C6) F_h - C_m X_h - C2 F_e - C4 X_e          (master)
///     Z_s X_e = C1 X_h + C3 F_h - C_s X_e - (1 + C5) F_e           (slave)
///     F_e = Z_e X_e                                                (environment)
///
/// Sign convention of Hashtrudi-Zaad and Salcudean: the slave's local force controller adds
/// -C5 F_e, so C5 = -1 cancels the environment's force on the slave. The dissertation's slave
/// force gain gamma is the part of F_e left uncancelled: 1 + C5 = gamma (gamma = 0 cancels fully).
/// Controller I (3.22) and Controller II (3.37) are built from the estimates Zhat_m = alpha Z_m,
/// Zhat_s = beta Z_s and Zhat_e = delta Z_e.

#include <algorithm>
#include <cmath>

#include "rsoi/teleoperation/polynomial.hpp"

namespace rsoi::teleoperation {

/// The plant and the local position controllers (SI). The defaults are the simulated testbed's:
/// sim_arm's PHANToM Premium 1.0 master (75 g) and 1.5 slave (136 g) with its 0.5 N s/m damping,
/// position_position's PD gains, and the prostate phantom's soft tissue linearised at 5 mm
/// (Hunt-Crossley k = 5000 N/m^1.5, n = 1.5: dF/dx = n k x^(n-1) = 530 N/m).
struct Plant {
  double master_mass_kg = 0.075;
  double master_damping_ns_per_m = 0.5;
  double slave_mass_kg = 0.136;
  double slave_damping_ns_per_m = 0.5;
  double master_kp_n_per_m = 400.0;  ///< C_m = kd s + kp (Controller I)
  double master_kd_ns_per_m = 6.0;
  double slave_kp_n_per_m = 400.0;  ///< C_s = kd s + kp
  double slave_kd_ns_per_m = 6.0;
  double env_stiffness_n_per_m = 530.0;  ///< Z_e = b_e s + k_e
  double env_damping_ns_per_m = 0.0;
  double hand_stiffness_n_per_m = 800.0;  ///< operator Z_h = b_h s + k_h (scripted's hand), free space only
  double hand_damping_ns_per_m = 10.0;

  Polynomial Zm() const { return Polynomial({0.0, master_damping_ns_per_m, master_mass_kg}); }
  Polynomial Zs() const { return Polynomial({0.0, slave_damping_ns_per_m, slave_mass_kg}); }
  Polynomial Cm() const { return Polynomial({master_kp_n_per_m, master_kd_ns_per_m}); }
  Polynomial Cs() const { return Polynomial({slave_kp_n_per_m, slave_kd_ns_per_m}); }
  Polynomial Ze() const { return Polynomial({env_stiffness_n_per_m, env_damping_ns_per_m}); }
  Polynomial Zh() const { return Polynomial({hand_stiffness_n_per_m, hand_damping_ns_per_m}); }
};

/// Accuracy of the estimates (1 = exact) and the slave force gain.
struct Estimates {
  double alpha = 1.0;  ///< Zhat_m = alpha Z_m
  double beta = 1.0;   ///< Zhat_s = beta Z_s
  double delta = 1.0;  ///< Zhat_e = delta Z_e
  double gamma = 0.0;  ///< 1 + C5: the fraction of F_e the slave still feels
};

enum class ControllerKind { kI, kII };

/// Where the loop of Figures 3.2 / 3.3 is broken to take the open-loop transfer function L: the
/// return difference is 1 + L = D / P, with D the closed loop's characteristic polynomial and P
/// that of the diagram with the broken branch removed.
enum class LoopBreak {
  kCoupling,         ///< the master-slave coupling (C1 forward, C2 Z_e + C4 back): P = Z_cm S
  kMasterInput,      ///< all of F_cm at the master's input: P = Z_m S
  kSlaveInput,       ///< all of F_cs at the slave's input: P = Z_cm (Z_s + Z_e)
  kForceChannel,     ///< C2 F_e only: P = Z_cm S + C4 C1
  kPositionChannel,  ///< C4 X_s only: P = Z_cm S + C2 Z_e C1
};

/// The D part of a master local controller C'_m = b s added to Controller II, as the text
/// suggests after (3.45) (a D or PD controller whose gain follows the contact state). Controller
/// II cancels the master's inertia and renders Zhat_e, so the master is left as the spring Zhat_e
/// on the mass the cancellation misses; a causal acceleration estimate gives alpha M_m back with a
/// lag, which on that spring is negative damping. b = floor + 2 zeta sqrt(alpha M_m Khat_e) damps
/// the cancelled inertia alpha M_m on the rendered stiffness at ratio zeta (the floor on every
/// axis, the rest along the push axis where Zhat_e acts; Khat_e = 0 in free space).
struct MasterDamping {
  double floor_ns_per_m = 0.0;
  double damping_ratio = 0.0;
  /// b along the push axis (N s/m) for the mass estimate alpha M_m and rendered stiffness khat_e.
  double AlongAxis(double alpha, double master_mass_kg, double khat_e_n_per_m) const {
    return floor_ns_per_m +
           2.0 * damping_ratio * std::sqrt(std::max(alpha * master_mass_kg, 0.0) * std::max(khat_e_n_per_m, 0.0));
  }
};

/// A closed loop: plant impedances and the eight controller blocks, all polynomials in s.
struct Loop {
  Polynomial zm, zs, ze;
  Polynomial cm, cs;
  Polynomial c1, c2, c3, c4, c5, c6;

  /// Transmitted admittance X_h / F_h (the inverse of the impedance transmitted to the operator).
  Rational Admittance() const;
  /// Its denominator: the characteristic polynomial of the loop with the operator off the master
  /// (condition 3 of 3.3.1 when Z_e is the tissue; with Z_e = 0, free space without operator).
  Polynomial CharacteristicPolynomial() const;
  /// Characteristic polynomial with an operator of impedance zh holding the master: D + Z_h N.
  Polynomial CharacteristicPolynomialWithOperator(const Polynomial& zh) const;
  /// Position tracking X_e / X_h and force tracking F_e / F_h (ideal: 1).
  Rational PositionTracking() const;
  Rational ForceTracking() const;
  /// The loop gain L with 1 + L = D / (Z_cm S): the master-slave coupling, broken at the master.
  Rational OpenLoop() const;
  /// L for the loop broken elsewhere (kCoupling is OpenLoop()).
  Rational OpenLoopBrokenAt(LoopBreak where) const;
};

/// The plant in free space: no environment, so Zhat_e = delta Z_e = 0 as well (the plugins use
/// Zhat_e = 0 while the estimate says the slave is out of contact).
Plant FreeSpace(Plant plant);

/// Controller I (3.22; Hashtrudi-Zaad and Salcudean 2002): C1 = Zhat_s + C_s, C2 = 1, C3 = 0,
/// C4 = -(Zhat_m + C_m), C5 = gamma - 1, C6 = 0. `master_pd = false` sets C_m = 0.
Loop ControllerI(const Plant& plant, const Estimates& e, bool master_pd = true);
/// Controller II (3.37): C1 = Zhat_s + C_s, C2 = 1, C3 = 0, C_m = Zhat_e - Zhat_m so that
/// C4 = -(Zhat_m + C_m) = -Zhat_e, C5 = gamma - 1, C6 = 0. `master_damping_ns_per_m` > 0 adds
/// C'_m = b s to C_m only (C4 stays -Zhat_e): the plugins' law (MasterDamping).
Loop ControllerII(const Plant& plant, const Estimates& e, double master_damping_ns_per_m = 0.0);
/// `master_pd` applies to Controller I only, `controller_2_master_damping_ns_per_m` to II only.
Loop MakeLoop(ControllerKind kind, const Plant& plant, const Estimates& e, bool master_pd = true,
              double controller_2_master_damping_ns_per_m = 0.0);

}  // namespace rsoi::teleoperation
