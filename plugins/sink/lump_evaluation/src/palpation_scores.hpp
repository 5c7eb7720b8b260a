#pragma once
// Every palpation's estimate against the phantom's truth: the final stiffness index K = k x_c^n
// and stiffness k of every mapped palpation (the last converged estimate in contact, what
// stiffness_map paints) against the tissue under the tool when that estimate was made (the
// phantom's law acts at the tool tip: a tool that slid from its contact point felt the tissue
// where it is, not where it touched), and against the tissue at the contact point; and the time
// from contact after which each stays within a tolerance of the contact point's truth until release.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <rsoi/msg/all.hpp>
#include <rsoi/phantom/phantom.hpp>
#include <rsoi/time.hpp>

namespace rsoi::lump_evaluation {

struct PalpationScore {
  double onset_s = 0.0;
  double contact_s = 0.0;                        ///< onset to release
  Eigen::Vector2d at = Eigen::Vector2d::Zero();  ///< palpated point, phantom frame
  double lump_fraction = 0.0;
  double true_k = 0.0;  ///< N/m^n of the phantom
  double true_n = 0.0;
  double true_index = 0.0;  ///< K = k x_c^n, N
  /// Where the tool was (phantom frame) when the final estimate was made (its value first published), the contact point
  /// when the tool's position is unknown, and the truth there: the tissue the estimate measured.
  Eigen::Vector2d end_at = Eigen::Vector2d::Zero();
  double end_k = 0.0;
  double end_index = 0.0;
  double slide_m = 0.0;                   ///< |end_at - at|
  bool mapped = false;                    ///< a converged estimate arrived in contact
  double index = 0.0;                     ///< final (last converged) K, N
  double k = 0.0;                         ///< final (last converged) k, N/m^n
  std::optional<double> index_settled_s;  ///< K within tolerance from then on, since contact
  std::optional<double> k_settled_s;      ///< k within tolerance from then on, since contact
  bool lump = false;                      ///< lump_fraction >= the lump level
};

/// Median and maximum of a sample, NaN when empty.
struct Spread {
  double median = 0.0;
  double max = 0.0;
  std::size_t count = 0;
};
Spread SpreadOf(std::vector<double> v);

class PalpationScores {
 public:
  void Configure(const phantom::Phantom* phantom, const Eigen::Vector3d& origin, double sample_depth, double x_c,
                 double tolerance, double lump_level);
  void Reset();
  /// One estimate, in the order published; `tool`: the tool tip (robot frame) at its time, if known.
  void Add(const msg::TissueEstimate& e, const std::optional<Eigen::Vector3d>& tool = std::nullopt);

  const std::vector<PalpationScore>& scores() const { return scores_; }
  /// |K - K_true| / K_true (or k) over the mapped palpations, soft or lump; the truth under the
  /// tool at the final estimate, or (`at_contact`) at the contact point.
  Spread IndexError(bool lump, bool at_contact = false) const;
  Spread StiffnessError(bool lump, bool at_contact = false) const;
  /// Settling time (s) over the mapped palpations; one that never settled counts as its contact time
  /// and is counted in `unsettled`.
  Spread Settled(bool lump, bool index, std::size_t* unsettled) const;
  double tolerance() const { return tolerance_; }

  /// palpations.csv: one row per palpation.
  void WriteCsv(const std::string& path) const;
  /// The distribution of settling times of k, soft and lump, as a cumulative plot.
  void WritePlot(const std::string& path) const;

 private:
  void Start(const msg::TissueEstimate& e);
  double IndexAt(const Eigen::Vector2d& at, double* k) const;
  void Finish(double release_s);

  const phantom::Phantom* phantom_ = nullptr;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double sample_depth_ = 0.0;
  double x_c_ = 0.003;
  double tolerance_ = 0.05;
  double lump_level_ = 0.5;
  std::vector<PalpationScore> scores_;
  std::optional<PalpationScore> current_;
  double last_stamp_s_ = 0.0;
  // Start of the current run of samples inside the band (k and K), if the last sample was inside.
  std::optional<double> index_inside_since_s_;
  std::optional<double> k_inside_since_s_;
};

}  // namespace rsoi::lump_evaluation
