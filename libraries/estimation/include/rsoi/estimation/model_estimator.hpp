#pragma once
/// @file
/// EstimatorComponent around a model class with Reset / Update / Parameters / Stiffness /
/// StiffnessIndex, so a plugin only reads its config into the model's settings.

#include <string>
#include <utility>
#include <vector>

#include "rsoi/estimation/estimator_component.hpp"

namespace rsoi::estimation {

template <class Model>
class ModelEstimator : public EstimatorComponent {
 protected:
  ModelEstimator(std::string model, std::vector<std::string> parameter_names)
      : EstimatorComponent(std::move(model), std::move(parameter_names)) {}

  void ResetModel() override { model_.Reset(); }
  ModelUpdate UpdateModel(const Indentation& s) override { return model_.Update(s); }
  void Parameters(double* si) const override { model_.Parameters(si); }
  double Stiffness() const override { return model_.Stiffness(); }
  double StiffnessIndex(double x_c) const override { return model_.StiffnessIndex(x_c); }

  Model model_;
};

}  // namespace rsoi::estimation
