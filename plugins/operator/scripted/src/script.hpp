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

enum class SegmentKind { kMove, kHold, kDescend, kIndent, kTrace, kFree };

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
  int touches = 0;
};

/// Expands config["script"]; throws ConfigError pointing at the offending step.
Script ParseScript(const Config& config, std::uint64_t seed);

/// Minimum-jerk blend 10 s^3 - 15 s^4 + 6 s^5 for s in [0, 1] (clamped).
double MinimumJerk(double s);

}  // namespace rsoi::scripted_operator
