// multi_estimator: online Kelvin-Voigt estimation by a grid of fixed candidates, monitoring
// signals and arg-min switching (Yamamoto 2011, A.2.4). The estimator is
// rsoi::estimation::MultiEstimator; this file reads its config.
#include <stdexcept>
#include <string>

#include <rsoi/estimation/model_estimator.hpp>
#include <rsoi/estimation/multi_estimator.hpp>
#include <rsoi/rsoi.hpp>

namespace {

class MultiEstimatorPlugin final : public rsoi::estimation::ModelEstimator<rsoi::estimation::MultiEstimator> {
 public:
  MultiEstimatorPlugin() : ModelEstimator("kelvin_voigt", {"b", "k"}) {}

 protected:
  void ConfigureModel(const rsoi::Config& config) override {
    rsoi::estimation::MultiEstimatorSettings s;
    Axis(config, "damping_grid", s.damping);
    Axis(config, "stiffness_grid", s.stiffness);
    s.lambda = config.Get<double>("monitor_lambda");
    const rsoi::Config initial = config.Get<rsoi::Config>("initial");
    s.initial = {initial.Get<double>("b", 0.0), initial.Get<double>("k", 0.0)};
    s.period_s = dt();
    try {
      model_.Configure(s);
    } catch (const std::invalid_argument& e) {
      config.Fail("", e.what());
    }
  }
  std::string Summary() const override { return std::to_string(model_.candidates()) + " candidates"; }

 private:
  static void Axis(const rsoi::Config& config, const char* key, rsoi::estimation::GridAxis& axis) {
    const rsoi::Config c = config.Get<rsoi::Config>(key);
    axis.min = c.Get<double>("min", axis.min);
    axis.max = c.Get<double>("max", axis.max);
    axis.count = c.Get<int>("count", axis.count);
    if (axis.count < 1) config.Fail(key, "expected count >= 1, got " + std::to_string(axis.count));
    if (!(axis.max >= axis.min)) {
      config.Fail(key, "expected max >= min, got [" + std::to_string(axis.min) + ", " + std::to_string(axis.max) + "]");
    }
  }
};

}  // namespace

RSOI_PLUGIN(MultiEstimatorPlugin, "multi_estimator", "1.0.0")
