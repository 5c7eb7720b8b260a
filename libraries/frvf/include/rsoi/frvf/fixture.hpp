#pragma once
/// @file
/// The point-cloud forbidden-region virtual fixture (Yamamoto 2011, 4.2.8; SCIENCE.md 7).
///
/// Offline, on the forbidden-region cloud in the robot (local) frame: uniform downsampling
/// (PCL UniformSampling), n nearest neighbours of every point (PCL KdTreeFLANN), the position
/// average filter P'_m = a P_m + (1 - a) mean(P_mi), the normal average filter (mean of the
/// n - 1 plane normals (P_m, P_mi, P_m(i+1)), each oriented outward), and an offset along the
/// outward (up) direction. Online, every tick: the closest filtered point P_l to the tool X,
/// D = n_l . (X - P_l), and f = -k D n_l while D < 0, else zero.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rsoi/frvf/kd_tree.hpp"

namespace rsoi::frvf {

/// Which coordinates the position filter averages: the dissertation's choice (the height along
/// `up` only) or all three.
enum class PositionFilterMode : std::uint8_t { kHeight, kXyz };

struct OfflineParams {
  double leaf_m = 0.0;  ///< uniform-sampling cell (m); 0: no downsampling
  int neighbours = 6;   ///< n
  bool position_filter = true;
  double alpha = 0.25;  ///< weight of the original point
  PositionFilterMode position_mode = PositionFilterMode::kHeight;
  bool normal_filter = true;  ///< false: the normal of the single plane (P_m, P_m1, P_m2)
  /// Average the planes' normals weighted by the triangles' areas (the cross products as they
  /// are) instead of as unit vectors (the dissertation): a nearly collinear triple then counts
  /// for little instead of adding a unit vector in a random direction.
  bool area_weighted = false;
  double offset_m = 0.01;                         ///< wall offset along `up`
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< outward / local vertical, unit
};

/// The processed cloud: wall points (offset applied) and their unit outward normals.
struct Surface {
  std::vector<Eigen::Vector3d> points;   ///< filtered surface points, before the offset
  std::vector<Eigen::Vector3d> wall;     ///< points + offset * up
  std::vector<Eigen::Vector3d> normals;  ///< unit, outward (n . up > 0 unless exactly vertical)
};

/// PCL UniformSampling: the input point nearest each occupied cell's centre, in input order of
/// the chosen points. leaf_m <= 0 returns the input unchanged.
std::vector<Eigen::Vector3d> UniformDownsample(const std::vector<Eigen::Vector3d>& points, double leaf_m);

/// The leaf size whose UniformDownsample keeps the count closest to `target` (bisection on a
/// log scale), for studies that fix the number of points.
double LeafForCount(const std::vector<Eigen::Vector3d>& points, std::size_t target);

/// Indices of the n nearest neighbours of every point (itself excluded), nearest first, with
/// PCL's KdTreeFLANN. Throws std::invalid_argument when there are fewer than n + 1 points.
std::vector<std::vector<int>> NearestNeighbours(const std::vector<Eigen::Vector3d>& points, int n);

/// Position average filter with weight alpha on the original point.
std::vector<Eigen::Vector3d> PositionFilter(const std::vector<Eigen::Vector3d>& points,
                                            const std::vector<std::vector<int>>& neighbours, double alpha,
                                            PositionFilterMode mode, const Eigen::Vector3d& up);

/// Unit normals: with `average`, the mean of the n - 1 plane normals (P_m, P_mi, P_m(i+1)),
/// each turned toward `up` before averaging; without, the first plane's normal only (the
/// nearest pair (P_mi, P_m(i+1)) not collinear with P_m: on a regular grid the two nearest are
/// often opposite). `area_weighted`: see OfflineParams. A fully degenerate neighbourhood falls
/// back to `up`.
std::vector<Eigen::Vector3d> Normals(const std::vector<Eigen::Vector3d>& points,
                                     const std::vector<std::vector<int>>& neighbours, bool average,
                                     const Eigen::Vector3d& up, bool area_weighted = false);

/// All offline steps. Throws std::invalid_argument (saying why) when the cloud is too small for
/// the neighbour count after downsampling.
Surface Process(const std::vector<Eigen::Vector3d>& cloud, const OfflineParams& params);

/// Colgate & Schenkel's passivity bound for a virtual wall sampled with period T on a device
/// with physical damping b (and virtual damping B = 0): b > K T / 2, i.e. K < 2 b / T.
double MaxStableStiffness(double device_damping_ns_per_m, double period_s);

/// Result of one force query.
struct Contact {
  std::uint32_t closest = KdTree::kNone;            ///< index into the surface's points
  double distance = 0.0;                            ///< D (m), negative inside the forbidden region
  bool inside = false;                              ///< D < 0 and within the region's lateral extent
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< N
};

/// The online part: a surface with its k-d tree. Immutable after construction, so a new one can
/// be built off the control loop and swapped in.
class Fixture {
 public:
  /// `edge_margin_m`: the wall ends where the tool's foot on the closest point's plane lies more
  /// than this from the point (outside the forbidden region's footprint no force is made).
  Fixture(Surface surface, double stiffness_n_per_m, double edge_margin_m);

  /// Closest point, D and force for the tool at `x`; `hint` is the previous answer's index
  /// (or KdTree::kNone). Never allocates.
  Contact Query(const Eigen::Vector3d& x, std::uint32_t hint) const;

  const Surface& surface() const { return surface_; }
  std::size_t size() const { return surface_.wall.size(); }
  double stiffness() const { return k_; }

 private:
  Surface surface_;
  KdTree tree_;
  double k_;
  double edge_margin_m_;
};

/// The dissertation's online search, for the benchmark: the distance from `x` to every point,
/// sorted with quicksort (std::sort), and the first taken. Allocates and is O(N log N).
std::uint32_t NearestBySortingAll(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& x);

}  // namespace rsoi::frvf
