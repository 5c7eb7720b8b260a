#pragma once
/// @file
/// Kelvin-Voigt f = b xdot + k x (+ a0 with `offset`) estimated by RLS with forgetting
/// (Yamamoto 2011, Appendix A.2.2: beta = 0.98, P0 = 100 I, theta0 = 0). SI throughout.

#include <stdexcept>

#include "rsoi/estimation/contact_session.hpp"
#include "rsoi/estimation/estimator_component.hpp"
#include "rsoi/estimation/rls.hpp"

namespace rsoi::estimation {

struct KelvinVoigtSettings {
  double beta = 0.98;
  double p0 = 100.0;
  double b0 = 0.0;  ///< N s/m
  double k0 = 0.0;  ///< N/m
  double a0 = 0.0;  ///< N (only with offset)
  bool offset = false;
};

class KelvinVoigtRls {
 public:
  static constexpr int kParameters = 3;  ///< b, k, a0
  void Configure(const KelvinVoigtSettings& s) {
    if (!(s.beta > 0.0 && s.beta <= 1.0)) throw std::invalid_argument("forgetting_factor: expected a number in (0, 1]");
    if (!(s.p0 > 0.0)) throw std::invalid_argument("p0: expected a number > 0");
    s_ = s;
    Eigen::Vector3d p0(s.p0, s.p0, s.offset ? s.p0 : 0.0);  // without offset a0 stays at 0
    rls_.Configure(s.beta, Eigen::Vector3d(s.b0, s.k0, s.offset ? s.a0 : 0.0), p0);
  }
  void Reset() { rls_.Reset(); }
  ModelUpdate Update(const Indentation& s) {
    const Eigen::Vector3d before = rls_.theta();
    const Eigen::Vector3d phi(s.xdot, s.x, s_.offset ? 1.0 : 0.0);
    rls_.Update(phi, s.f);
    return {phi.dot(rls_.theta()), RelativeIncrement(rls_.theta(), before)};
  }
  void Parameters(double* si) const {
    si[0] = rls_.theta()[0];
    si[1] = rls_.theta()[1];
    si[2] = rls_.theta()[2];
  }
  double Stiffness() const { return rls_.theta()[1]; }
  double StiffnessIndex(double x_c) const { return rls_.theta()[1] * x_c; }

 private:
  KelvinVoigtSettings s_;
  Rls<3> rls_;
};

}  // namespace rsoi::estimation
