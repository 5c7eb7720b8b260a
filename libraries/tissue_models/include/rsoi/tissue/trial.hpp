#pragma once
/// @file
/// Palpation trials: one contact each, as the offline validation reads them, and the cutting of
/// a testbed recording (csv_sink files) into trials.
///
/// Trial CSV format `rsoi.palpation_trial/1` (what a researcher with real data supplies):
///   - optional leading comment lines starting with '#';
///   - a header naming the columns, in any order: required `t` (s), `x` (m, indentation along the
///     palpation direction from the contact point, positive into the tissue), `xdot` (m/s),
///     `xddot` (m/s^2), `f` (N, force of the tissue on the tool along the same axis, positive
///     pushing back); optional `region` (`soft` or `hard`, the same on every row) and
///     `contact_x`, `contact_y`, `contact_z` (m, where the contact began); other columns are
///     ignored;
///   - one row per sample, `t` strictly increasing, every value finite.
/// Errors name the file, the line, the column and what was expected.

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rsoi/tissue/models.hpp"

namespace rsoi::tissue {

enum class Region { kUnknown, kSoft, kHard };
std::string_view ToString(Region region);  ///< "soft", "hard", "unknown"

struct Trial {
  std::string name;  ///< file stem, or "trial_NNN" when cut from a recording
  Region region = Region::kUnknown;
  std::vector<double> t;  ///< s
  std::vector<Sample> samples;
  std::optional<Eigen::Vector3d> contact;  ///< m, where the contact began
};

/// A malformed trial or recording file: the message names file, line, column and expectation.
class TrialFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Read one trial CSV. Throws TrialFormatError.
Trial ReadTrialCsv(const std::filesystem::path& file);
/// Write one trial CSV (the format above, `region` and contact columns included when known).
void WriteTrialCsv(const Trial& trial, const std::filesystem::path& file);

struct CutOptions {
  /// Unit palpation direction (into the tissue) in the recording's frame.
  Eigen::Vector3d direction = Eigen::Vector3d(0.0, 0.0, -1.0);
  /// Contacts with fewer samples are dropped (flicker at the threshold), listed in `skipped`.
  std::size_t min_samples = 100;
  /// Contacts whose location is within `hard_radius` (m) of `hard_center` in the plane normal to
  /// `direction` are labelled hard, others soft; without a centre every trial is kUnknown.
  std::optional<Eigen::Vector3d> hard_center;
  double hard_radius = 0.0;
  /// File names inside the recording directory (csv_sink output).
  std::string position_file = "slave_cp.csv";       ///< rsoi.msg.Pose: x, y, z
  std::string velocity_file = "slave_cv.csv";       ///< rsoi.msg.Twist: vx, vy, vz
  std::string force_file = "force.csv";             ///< rsoi.msg.Wrench: fx, fy, fz (force on the tool)
  std::string contact_file = "sensor_contact.csv";  ///< rsoi.msg.ContactEvent: in_contact, x, y, z
};

struct CutResult {
  std::vector<Trial> trials;
  std::vector<std::string> skipped;  ///< one line per dropped contact, saying why
};

/// Cut a testbed recording into one trial per contact of the contact file (a run of
/// `in_contact` = 1). x is the tool position's displacement along `direction` since the first
/// contact sample, xdot the velocity along it, xddot its central difference (one-sided at the
/// ends), f minus the force along `direction`. Rows are joined on their stamps; a stamp missing
/// from one file is a TrialFormatError naming it.
CutResult CutRecording(const std::filesystem::path& recording_dir, const CutOptions& options = {});

}  // namespace rsoi::tissue
