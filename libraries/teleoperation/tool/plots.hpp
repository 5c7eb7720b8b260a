#pragma once
// PNG figures of rsoi-teleop-analysis, drawn with OpenCV: Bode plots (magnitude and phase
// panels, one curve per parameter value) and maps over (alpha, beta) with unstable points white.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace rsoi::teleoperation::plots {

struct Curve {
  std::string label;
  Eigen::VectorXd omega_rad_s;
  Eigen::VectorXd magnitude_db;
  Eigen::VectorXd phase_deg;
  bool thick = false;   ///< the ideal-estimate case, drawn thick as in the dissertation
  bool dashed = false;  ///< Controller I in the mixed figures
};

/// Two panels side by side (e.g. Controller I | Controller II), each magnitude over phase.
void WriteBode(const std::string& path, const std::string& title, const std::vector<std::string>& panel_titles,
               const std::vector<std::vector<Curve>>& panels);

struct Map {
  std::string title;
  Eigen::VectorXd alphas;  ///< x axis
  Eigen::VectorXd betas;   ///< y axis
  Eigen::MatrixXd values;  ///< values(i, j) at alphas[i], betas[j]; NaN = unstable (white)
  bool binary = false;     ///< stable / unstable only
};

/// Maps side by side with a shared colour scale per map (jet), a colour bar and its range.
void WriteMaps(const std::string& path, const std::vector<Map>& maps);

}  // namespace rsoi::teleoperation::plots
