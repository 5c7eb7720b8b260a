// rls_hunt_crossley: online Hunt-Crossley estimation by two coupled RLS estimators (Diolaiti et
// al. 2005 with the offset a0, Yamamoto 2011 2.5.1). The estimator itself is
// rsoi::estimation::HuntCrossleyRls; this file reads its config.
#include <stdexcept>
#include <string>

#include <rsoi/estimation/hunt_crossley_rls.hpp>
#include <rsoi/estimation/model_estimator.hpp>
#include <rsoi/rsoi.hpp>

namespace {

using rsoi::estimation::HuntCrossleyRls;

class RlsHuntCrossley final : public rsoi::estimation::ModelEstimator<HuntCrossleyRls> {
 public:
  RlsHuntCrossley() : ModelEstimator("hunt_crossley", {"a0", "k", "lambda", "n", "x0"}) {}

 protected:
  void ConfigureModel(const rsoi::Config& config) override {
    rsoi::estimation::HuntCrossleySettings s;
    const rsoi::Config initial = config.Get<rsoi::Config>("initial");
    s.a0 = initial.Get<double>("a0", s.a0);
    s.k = initial.Get<double>("k", s.k);
    s.lambda = initial.Get<double>("lambda", s.lambda);
    s.n = initial.Get<double>("n", s.n);
    const auto beta = config.Get<std::vector<double>>("forgetting_factor");
    const auto p0 = config.Get<std::vector<double>>("p0");
    const auto n_range = config.Get<std::vector<double>>("n_range");
    if (beta.size() != 2) config.Fail("forgetting_factor", "expected two numbers in (0, 1]");
    if (p0.size() != 2) config.Fail("p0", "expected two numbers > 0");
    if (n_range.size() != 2 || !(n_range[0] < n_range[1])) config.Fail("n_range", "expected [min, max] with min < max");
    s.beta1 = beta[0];
    s.beta2 = beta[1];
    s.p0_1 = Eigen::Vector3d::Constant(p0[0]);
    s.p0_2 = p0[1];
    s.n_min = n_range[0];
    s.n_max = n_range[1];
    s.unit_m = config.Get<double>("working_unit_m");
    s.min_log_depth_m = config.Get<double>("min_log_depth_m");
    s.compensate_contact_offset = config.Get<bool>("compensate_contact_offset");
    s.offset_samples = config.Get<int>("offset_samples");
    s.warm_start = config.Get<bool>("warm_start");
    s.hold_a0 = config.Get<bool>("hold_a0");
    s.session_n = config.Get<std::string>("n_estimate") == "session";
    s.hold_on_unloading = config.Get<double>("hold_on_unloading");
    if (!(s.n >= s.n_min && s.n <= s.n_max)) {
      config.Fail("initial", "expected n inside n_range [" + std::to_string(s.n_min) + ", " + std::to_string(s.n_max) +
                                 "], got " + std::to_string(s.n));
    }
    try {
      model_.Configure(s);
    } catch (const std::invalid_argument& e) {
      config.Fail("", e.what());
    }
  }
  std::string Summary() const override {
    const auto& k = model_.skips();
    return std::to_string(k.not_indented) + " update(s) skipped at x <= 0, " + std::to_string(k.log_guard) +
           " Gamma2 update(s) skipped by the log guard, " + std::to_string(k.n_clamped) + " n clamp(s), " +
           std::to_string(k.warm_starts) + " warm start(s), " + std::to_string(k.unloading_holds) +
           " palpation(s) held while unloading, session n " + std::to_string(model_.n()) + " over " +
           std::to_string(model_.session_size()) + " palpation(s)";
  }
};

}  // namespace

RSOI_PLUGIN(RlsHuntCrossley, "rls_hunt_crossley", "1.0.0")
