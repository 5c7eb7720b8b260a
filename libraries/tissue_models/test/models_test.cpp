#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "rsoi/tissue/models.hpp"

namespace rsoi::tissue {
namespace {

TEST(TissueModels, TableHasSevenModelsWithTheirParameters) {
  EXPECT_EQ(Info(ModelId::kKelvinVoigt).parameters.size(), 3u);
  EXPECT_EQ(Info(ModelId::kMassDamperSpring).parameters.size(), 4u);
  EXPECT_EQ(Info(ModelId::kPolynomial4).parameters.size(), 5u);
  EXPECT_EQ(Info(ModelId::kHuntCrossley).parameters[2].name, "lambda");
  EXPECT_FALSE(Info(ModelId::kHuntCrossley).linear);
  for (const ModelId m : kAllModels) EXPECT_EQ(Info(m).number, static_cast<int>(m));
}

TEST(TissueModels, UnitsNameTheLengthSystem) {
  EXPECT_EQ(ParameterUnit(ModelId::kKelvinVoigt, 0, Units::kSI), "N");
  EXPECT_EQ(ParameterUnit(ModelId::kKelvinVoigt, 1, Units::kSI), "N/m");
  EXPECT_EQ(ParameterUnit(ModelId::kKelvinVoigt, 2, Units::kDissertation), "N s/cm");
  EXPECT_EQ(ParameterUnit(ModelId::kMassDamperSpring, 3, Units::kSI), "N s^2/m");
  EXPECT_EQ(ParameterUnit(ModelId::kPolynomial4, 4, Units::kDissertation), "N/cm^4");
  EXPECT_EQ(ParameterUnit(ModelId::kHuntCrossley, 1, Units::kDissertation), "N/cm^n");
  EXPECT_EQ(ParameterUnit(ModelId::kHuntCrossley, 2, Units::kSI), "N s/m^(n+1)");
  EXPECT_EQ(ParameterUnit(ModelId::kHuntCrossley, 3, Units::kSI), "1");
}

TEST(TissueModels, ConvertsThePhantomsHuntCrossleyFromCentimetres) {
  // manifests/phantoms/prostate.json: k_SI = k_cm 100^n, lambda_SI = lambda_cm 100^(n+1).
  const Eigen::VectorXd cm = (Eigen::VectorXd(4) << 0.1, 5.0, 0.5, 1.5).finished();
  const Eigen::VectorXd si = ConvertParameters(ModelId::kHuntCrossley, cm, Units::kDissertation, Units::kSI);
  EXPECT_DOUBLE_EQ(si(0), 0.1);
  EXPECT_NEAR(si(1), 5000.0, 1e-9);
  EXPECT_NEAR(si(2), 50000.0, 1e-7);
  EXPECT_DOUBLE_EQ(si(3), 1.5);
  const Eigen::VectorXd back = ConvertParameters(ModelId::kHuntCrossley, si, Units::kSI, Units::kDissertation);
  EXPECT_LT((back - cm).norm(), 1e-12);
}

TEST(TissueModels, ConvertedParametersGiveTheSameForce) {
  const Sample s{0.004, 0.01, -0.2, 0.0};
  const Eigen::VectorXd cm = (Eigen::VectorXd(5) << 0.02, 1.0, 2.0, -0.5, 0.3).finished();
  const Eigen::VectorXd si = ConvertParameters(ModelId::kPolynomial4, cm, Units::kDissertation, Units::kSI);
  const double x = 0.4;  // cm
  EXPECT_NEAR(Force(ModelId::kPolynomial4, si, s), 0.02 + 1.0 * x + 2.0 * x * x - 0.5 * x * x * x + 0.3 * x * x * x * x,
              1e-12);
  const Eigen::VectorXd mds = (Eigen::VectorXd(4) << 0.1, 200.0, 50.0, 0.5).finished();
  EXPECT_NEAR(Force(ModelId::kMassDamperSpring, mds, s), 0.1 + 200 * 0.004 + 50 * 0.01 - 0.5 * 0.2, 1e-12);
}

TEST(TissueModels, HuntCrossleyHasNoElasticForceWithoutIndentation) {
  const Eigen::VectorXd hc = (Eigen::VectorXd(4) << 0.05, 5000.0, 50000.0, 1.5).finished();
  EXPECT_DOUBLE_EQ(Force(ModelId::kHuntCrossley, hc, {0.0, 0.01, 0.0, 0.0}), 0.05);
  EXPECT_DOUBLE_EQ(Force(ModelId::kHuntCrossley, hc, {-0.001, 0.01, 0.0, 0.0}), 0.05);
  EXPECT_NEAR(Force(ModelId::kHuntCrossley, hc, {0.002, 0.0, 0.0, 0.0}), 0.05 + 5000 * std::pow(0.002, 1.5), 1e-12);
}

TEST(TissueModels, StiffnessIndexIsTheElasticForceAtTheDepthInEveryUnitSystem) {
  const Eigen::VectorXd si = (Eigen::VectorXd(4) << 0.0, 5000.0, 0.0, 1.5).finished();
  const Eigen::VectorXd cm = ConvertParameters(ModelId::kHuntCrossley, si, Units::kSI, Units::kDissertation);
  EXPECT_NEAR(StiffnessIndex(si, 0.004), 5000 * std::pow(0.004, 1.5), 1e-12);
  EXPECT_NEAR(StiffnessIndex(cm, 0.4), StiffnessIndex(si, 0.004), 1e-12);
}

TEST(TissueModels, UnknownModelKeyListsTheValidOnes) {
  EXPECT_EQ(ModelFromKey("hunt_crossley"), ModelId::kHuntCrossley);
  EXPECT_EQ(ModelFromKey("6"), ModelId::kPolynomial2Damping);
  try {
    (void)ModelFromKey("kelvin");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "unknown tissue model \"kelvin\"; expected one of kelvin_voigt, mass_damper_spring, polynomial2, "
                 "polynomial3, polynomial4, polynomial2_damping, hunt_crossley (or the number 1-7)");
  }
}

}  // namespace
}  // namespace rsoi::tissue
