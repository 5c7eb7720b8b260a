// adaptive_identification: online Kelvin-Voigt estimation by adaptive identification (Yamamoto
// 2011, A.2.3). The estimator is rsoi::estimation::AdaptiveIdentification; this file reads its config.
#include <stdexcept>

#include <rsoi/estimation/adaptive_identification.hpp>
#include <rsoi/estimation/model_estimator.hpp>
#include <rsoi/rsoi.hpp>

namespace {

class AdaptiveIdentificationPlugin final
    : public rsoi::estimation::ModelEstimator<rsoi::estimation::AdaptiveIdentification> {
 public:
  AdaptiveIdentificationPlugin() : ModelEstimator("kelvin_voigt", {"b", "k"}) {}

 protected:
  void ConfigureModel(const rsoi::Config& config) override {
    rsoi::estimation::AdaptiveIdentificationSettings s;
    const auto g = config.Get<std::vector<double>>("gain_matrix");
    if (g.size() != 4) config.Fail("gain_matrix", "expected 4 numbers (a row-major 2x2 matrix)");
    s.gain << g[0], g[1], g[2], g[3];
    const rsoi::Config initial = config.Get<rsoi::Config>("initial");
    s.theta0 = {initial.Get<double>("b", 0.0), initial.Get<double>("k", 0.0)};
    s.period_s = dt();
    try {
      model_.Configure(s);
    } catch (const std::invalid_argument& e) {
      config.Fail("gain_matrix", e.what());
    }
  }
};

}  // namespace

RSOI_PLUGIN(AdaptiveIdentificationPlugin, "adaptive_identification", "1.0.0")
