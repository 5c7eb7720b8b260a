#pragma once
/// @file
/// Synthetic palpation trials from known parameters: for tests, benchmarks and for checking a
/// fitting pipeline before real data. The indentation is a sum of two raised cosines, so x,
/// xdot and xddot are not collinear (every model's parameters are identifiable):
///   x(t) = depth (0.5 (1 - cos w t) + 0.15 (1 - cos 2.7 w t)) / 1.3,  w = 2 pi cycles / duration,
/// xdot and xddot its exact derivatives, f = the model's force plus seeded Gaussian noise.

#include <cstdint>
#include <string>

#include "rsoi/tissue/trial.hpp"

namespace rsoi::tissue {

struct SyntheticOptions {
  double depth = 0.005;   ///< m, peak indentation scale
  double duration = 2.0;  ///< s
  double rate_hz = 1000.0;
  int cycles = 2;            ///< palpations within the trial (without losing contact)
  double noise_std = 0.003;  ///< N, Gaussian force noise (the force_sensor's default)
  std::uint64_t seed = 1;
};

Trial SyntheticTrial(ModelId model, const Eigen::VectorXd& theta_si, const SyntheticOptions& options = {},
                     Region region = Region::kSoft, std::string name = "synthetic");

}  // namespace rsoi::tissue
