#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rsoi/msg/header.hpp"

namespace rsoi::msg {

/// Contact between the tool and tissue: set at contact onset, cleared at release.
struct ContactEvent {
  RSOI_MESSAGE_TYPE("rsoi.msg.ContactEvent", 1);
  Header header;
  bool in_contact = false;
  Eigen::Vector3d location = Eigen::Vector3d::Zero();  ///< tool tip at contact onset (m)
  double normal_force = 0.0;                           ///< axial force at this sample (N)
  RSOI_FIELDS(ContactEvent, header, in_contact, location, normal_force);
};

/// Output of an online tissue estimator, published every tick.
struct TissueEstimate {
  RSOI_MESSAGE_TYPE("rsoi.msg.TissueEstimate", 1);
  Header header;
  std::string model;                         ///< "hunt_crossley", "kelvin_voigt", ...
  std::vector<std::string> parameter_names;  ///< SI names, e.g. {"k", "b", "n", "a0"}
  std::vector<double> parameters;            ///< same order as parameter_names
  double stiffness = 0.0;                    ///< N/m (or model-specific SI unit)
  double stiffness_index = 0.0;              ///< K = k x_c^n (N)
  bool converged = false;
  double residual = 0.0;  ///< |f - f_hat| (N)
  bool in_contact = false;
  Eigen::Vector3d contact_location = Eigen::Vector3d::Zero();  ///< palpated point (m)
  RSOI_FIELDS(TissueEstimate, header, model, parameter_names, parameters, stiffness, stiffness_index, converged,
              residual, in_contact, contact_location);
};

}  // namespace rsoi::msg
