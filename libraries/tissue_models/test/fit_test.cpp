// Batch fits on synthetic palpations from known parameters plus the force sensor's noise
// (0.003 N, seeded): every model's parameters are recovered; Hunt-Crossley converges from a poor
// start; non-convergence and degenerate data are reported with a message.
#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>

#include "rsoi/tissue/fit.hpp"
#include "rsoi/tissue/synthetic.hpp"

namespace rsoi::tissue {
namespace {

Eigen::VectorXd Cm(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

/// Plausible parameters in the dissertation's units (N, cm, s), of the size of Table 2.3.
Eigen::VectorXd TruthCm(ModelId m) {
  switch (m) {
    case ModelId::kKelvinVoigt:
      return Cm({0.05, 2.0, 0.5});
    case ModelId::kMassDamperSpring:
      return Cm({0.05, 2.0, 0.5, 0.005});  // m = 0.5 kg
    case ModelId::kPolynomial2:
      return Cm({0.02, 1.0, 2.0});
    case ModelId::kPolynomial3:
      return Cm({0.02, 1.0, 2.0, -0.5});
    // Top coefficients large enough to matter over 8 mm: x^3 and x^4 are nearly collinear there.
    case ModelId::kPolynomial4:
      return Cm({0.02, 1.0, 2.0, -2.0, 1.5});
    case ModelId::kPolynomial2Damping:
      return Cm({0.02, 1.0, 2.0, 0.3});
    case ModelId::kHuntCrossley:
      return Cm({0.02, 5.0, 0.5, 1.5});
  }
  return {};
}

class EveryModel : public ::testing::TestWithParam<ModelId> {};

// Tolerance: each parameter within 4 standard errors (the fit's own s^2 (X^T X)^-1) of its true
// value, and that standard error under 5 % of the value (a0: under 0.01 N), so the bound means
// recovery. The polynomial models need the deeper palpation (8 mm) for their top coefficients.
TEST_P(EveryModel, RecoversItsParametersFromNoisySyntheticData) {
  const ModelId model = GetParam();
  const Eigen::VectorXd truth_cm = TruthCm(model);
  const Eigen::VectorXd truth = ConvertParameters(model, truth_cm, Units::kDissertation, Units::kSI);
  const Trial trial = SyntheticTrial(model, truth, {.depth = 0.008, .seed = 42});
  const FitResult fit = Fit(model, trial.samples);
  ASSERT_TRUE(fit.ok()) << fit.message;
  ASSERT_EQ(fit.standard_error.size(), truth.size());
  const Eigen::VectorXd got = ConvertParameters(model, fit.theta, Units::kSI, Units::kDissertation);
  const Eigen::VectorXd se = fit.standard_error.cwiseProduct(got.cwiseQuotient(fit.theta));
  for (Eigen::Index j = 0; j < truth.size(); ++j) {
    const std::string name(Info(model).parameters[static_cast<std::size_t>(j)].name);
    std::printf("%s %s: truth %.5g, fit %.5g, standard error %.3g (N, cm)\n", Info(model).key.data(), name.c_str(),
                truth_cm(j), got(j), se(j));
    EXPECT_NEAR(got(j), truth_cm(j), 4 * se(j)) << Info(model).key << " " << name;
    EXPECT_LT(se(j), j == 0 ? 0.01 : 0.05 * std::abs(truth_cm(j))) << Info(model).key << " " << name;
  }
  EXPECT_NEAR(fit.rms_residual, 0.003, 0.0003) << "the residual is the sensor noise";
}

TEST_P(EveryModel, IsExactOnNoiseFreeData) {
  const ModelId model = GetParam();
  const Eigen::VectorXd truth = ConvertParameters(model, TruthCm(model), Units::kDissertation, Units::kSI);
  const FitResult fit = Fit(model, SyntheticTrial(model, truth, {.noise_std = 0.0}).samples);
  ASSERT_TRUE(fit.ok()) << fit.message;
  EXPECT_LT(((fit.theta - truth).array() / truth.array().abs()).abs().maxCoeff(), 1e-5);
  EXPECT_LT(fit.rms_residual, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(TableTwoPointOne, EveryModel, ::testing::ValuesIn(kAllModels),
                         [](const auto& p) { return std::string(Info(p.param).key); });

Eigen::VectorXd HcTruth() {
  return ConvertParameters(ModelId::kHuntCrossley, TruthCm(ModelId::kHuntCrossley), Units::kDissertation, Units::kSI);
}

TEST(HuntCrossleyFit, ConvergesFromAPoorStart) {
  const Trial trial = SyntheticTrial(ModelId::kHuntCrossley, HcTruth(), {.seed = 7});
  HuntCrossleyOptions options;
  // a0 = 0, k = 1 N/cm^3, lambda = 0, n = 3: far from (0.02, 5, 0.5, 1.5).
  options.initial =
      ConvertParameters(ModelId::kHuntCrossley, Cm({0.0, 1.0, 0.0, 3.0}), Units::kDissertation, Units::kSI);
  const FitResult fit = FitHuntCrossley(trial.samples, options);
  ASSERT_TRUE(fit.ok()) << fit.message;
  const Eigen::VectorXd got = ConvertParameters(ModelId::kHuntCrossley, fit.theta, Units::kSI, Units::kDissertation);
  EXPECT_NEAR(got(1), 5.0, 0.25);
  EXPECT_NEAR(got(2), 0.5, 0.025);
  EXPECT_NEAR(got(3), 1.5, 0.075);
  EXPECT_GT(fit.iterations, 3);
  EXPECT_LT(fit.increment_norm, 1e-3);
}

TEST(HuntCrossleyFit, ConvergesFromZero) {
  // The dissertation met local minima from a zero start with Gauss-Newton; the damped steps
  // get out of the flat start (k = lambda = 0 makes dg/dn vanish).
  HuntCrossleyOptions options;
  options.initial = Eigen::Vector4d::Zero();
  const FitResult fit =
      FitHuntCrossley(SyntheticTrial(ModelId::kHuntCrossley, HcTruth(), {.seed = 8}).samples, options);
  ASSERT_TRUE(fit.ok()) << fit.message;
  EXPECT_NEAR(fit.theta(3), 1.5, 0.075);
}

TEST(HuntCrossleyFit, ReportsNonConvergenceWithTheLastIncrement) {
  HuntCrossleyOptions options;
  options.initial =
      ConvertParameters(ModelId::kHuntCrossley, Cm({0.0, 1.0, 0.0, 3.0}), Units::kDissertation, Units::kSI);
  options.max_iterations = 2;
  const FitResult fit = FitHuntCrossley(SyntheticTrial(ModelId::kHuntCrossley, HcTruth()).samples, options);
  EXPECT_EQ(fit.status, FitStatus::kNotConverged);
  EXPECT_EQ(fit.iterations, 2);
  EXPECT_TRUE(fit.message.starts_with("hunt_crossley: did not converge in 2 iterations: last accepted increment norm "))
      << fit.message;
  EXPECT_TRUE(fit.message.ends_with(" >= 0.001")) << fit.message;
  EXPECT_EQ(fit.theta.size(), 4) << "the last iterate is kept for inspection";
}

TEST(HuntCrossleyFit, ReportsDataWithoutIndentationAsDegenerate) {
  std::vector<Sample> flat(500, Sample{0.0, 0.0, 0.0, 0.1});
  const FitResult fit = FitHuntCrossley(flat);
  EXPECT_EQ(fit.status, FitStatus::kDegenerate);
  EXPECT_EQ(fit.message,
            "hunt_crossley: degenerate data: 0 samples with x > 0 (need at least 4 to identify k, lambda and n)");
}

TEST(HuntCrossleyFit, ReportsAConstantIndentationAsNotIdentifiable) {
  std::vector<Sample> hold(500, Sample{0.003, 0.0, 0.0, 0.8});
  const FitResult fit = FitHuntCrossley(hold);
  EXPECT_EQ(fit.status, FitStatus::kDegenerate);
  EXPECT_NE(fit.message.find("degenerate data"), std::string::npos) << fit.message;
}

TEST(LinearFit, ReportsRankDeficientRegressors) {
  // No velocity at all: Kelvin-Voigt's b is not identifiable.
  std::vector<Sample> samples;
  for (int i = 0; i < 200; ++i) samples.push_back({0.0001 * i, 0.0, 0.0, 0.02 * i});
  const FitResult fit = FitLinear(ModelId::kKelvinVoigt, samples);
  EXPECT_EQ(fit.status, FitStatus::kDegenerate);
  EXPECT_EQ(fit.message,
            "kelvin_voigt: degenerate data: the regressors are linearly dependent (rank 2 of 3); the palpation needs "
            "varying indentation (and velocity, acceleration)");
}

TEST(LinearFit, ReportsTooFewAndNonFiniteSamples) {
  std::vector<Sample> three(3, Sample{0.001, 0.0, 0.0, 0.1});
  EXPECT_EQ(FitLinear(ModelId::kKelvinVoigt, three).message,
            "kelvin_voigt: degenerate data: 3 samples for 3 parameters (need more samples than parameters)");
  std::vector<Sample> samples(10, Sample{0.001, 0.0, 0.0, 0.1});
  samples[4].f = std::numeric_limits<double>::quiet_NaN();
  const FitResult fit = FitLinear(ModelId::kPolynomial2, samples);
  EXPECT_EQ(fit.status, FitStatus::kDegenerate);
  EXPECT_EQ(fit.message, "polynomial2: degenerate data: sample 4 is not finite");
}

}  // namespace
}  // namespace rsoi::tissue
