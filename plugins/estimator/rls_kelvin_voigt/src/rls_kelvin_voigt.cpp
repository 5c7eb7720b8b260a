// rls_kelvin_voigt: online Kelvin-Voigt estimation by RLS with forgetting (Yamamoto 2011, A.2.2).
// The estimator is rsoi::estimation::KelvinVoigtRls; this file reads its config.
#include <stdexcept>

#include <rsoi/estimation/kelvin_voigt_rls.hpp>
#include <rsoi/estimation/model_estimator.hpp>
#include <rsoi/rsoi.hpp>

namespace {

class RlsKelvinVoigt final : public rsoi::estimation::ModelEstimator<rsoi::estimation::KelvinVoigtRls> {
 public:
  RlsKelvinVoigt() : ModelEstimator("kelvin_voigt", {"b", "k", "a0"}) {}

 protected:
  void ConfigureModel(const rsoi::Config& config) override {
    rsoi::estimation::KelvinVoigtSettings s;
    s.beta = config.Get<double>("forgetting_factor");
    s.p0 = config.Get<double>("p0");
    const rsoi::Config initial = config.Get<rsoi::Config>("initial");
    s.b0 = initial.Get<double>("b", 0.0);
    s.k0 = initial.Get<double>("k", 0.0);
    s.a0 = initial.Get<double>("a0", 0.0);
    s.offset = config.Get<bool>("offset");
    try {
      model_.Configure(s);
    } catch (const std::invalid_argument& e) {
      config.Fail("", e.what());
    }
  }
};

}  // namespace

RSOI_PLUGIN(RlsKelvinVoigt, "rls_kelvin_voigt", "1.0.0")
