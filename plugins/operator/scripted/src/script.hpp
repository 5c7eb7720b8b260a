#pragma once
/// @file
/// The operator's script, expanded at configure time into a flat list of primitive segments so
/// that stepping never allocates. A palpation is move-above, descend-until-contact, indent,
/// hold, lift; a raster is a serpentine grid of palpations; a trace is move-above, descend,
/// follow a path at a regulated normal force, lift. Positions are in the master's frame (m); the
/// palpation direction is -z.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include <rsoi/config.hpp>

namespace rsoi::scripted_operator {

enum class SegmentKind { kMove, kHold, kDescend, kIndent, kTrace, kFree, kRefine };

struct Segment {
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  SegmentKind kind = SegmentKind::kHold;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< move: destination
  double duration_s = 0.0;                           ///< move (0: from speed), hold, indent, free
  double speed_mps = 0.0;                            ///< move (when duration_s is 0), descend, trace
  double distance_m = 0.0;                           ///< descend: give up after this; indent: depth
  double force_n = 0.0;                              ///< trace: normal force held
  std::size_t path_begin = 0;                        ///< trace: its points in Script::path
  std::size_t path_end = 0;
  std::size_t on_no_contact = kNone;  ///< descend: where to go when nothing is touched
  std::size_t free_index = 0;         ///< free: its waves in Script::waves
  bool lift = false;                  ///< move: this one ends a palpation or a trace
  double ramp_s = 0.0;                ///< descend: time to reach speed_mps from rest
  bool closed_loop = false;           ///< indent: the handle, not the hand, goes depth_m down
  int touch = -1;                     ///< palpation / trace number (descend)
  std::size_t refine_index = 0;       ///< refine: its step in Script::refines
  bool disabled = false;              ///< a refine's unused palpation slot: skipped
};

/// A refine step: palpations on a finer lattice around the region the stiffness map shows as
/// hard, planned when the step is reached (from the map as it then is) into palpation slots
/// reserved at configure (each kSlotSegments segments: move above, descend, indent, hold, lift).
struct Refine {
  static constexpr std::size_t kSlotSegments = 5;
  Eigen::Vector3d corner = Eigen::Vector3d::Zero();  ///< a lattice point; z: the height palpations start from
  double spacing_m = 0.0035;
  double margin_m = 0.0035;
  double level = 0.5;         ///< of the map's contrast, from its median to its peak
  double min_coverage = 0.5;  ///< texels with less summed saturation were not palpated
  std::array<double, 4> roi_m{};
  double texel_m = 0.0005;
  std::size_t first_slot = 0;  ///< segment index of the first slot's first segment
  std::size_t slots = 0;
  std::vector<Eigen::Vector2d> earlier;  ///< (x, y) of the palpations scripted before it: not palpated again
};

/// One axis of a free movement: three seeded sinusoids.
struct FreeWaves {
  Eigen::Vector3d amplitude_m = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 3> frequency_hz{};
  std::array<Eigen::Vector3d, 3> phase_rad{};
};

struct Script {
  std::vector<Segment> segments;
  std::vector<Eigen::Vector2d> path;
  std::vector<FreeWaves> waves;
  std::vector<Refine> refines;
  int touches = 0;
};

/// Expands config["script"]; throws ConfigError pointing at the offending step.
Script ParseScript(const Config& config, std::uint64_t seed);

/// Minimum-jerk blend 10 s^3 - 15 s^4 + 6 s^5 for s in [0, 1] (clamped).
double MinimumJerk(double s);

}  // namespace rsoi::scripted_operator
