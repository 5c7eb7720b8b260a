#pragma once
/// @file
/// The point-cloud forbidden-region virtual fixture (Yamamoto 2011, 4.2.8; SCIENCE.md 7).
///
/// Offline, on the forbidden-region cloud in the robot (local) frame: uniform downsampling
/// (PCL UniformSampling), n nearest neighbours of every point (PCL KdTreeFLANN), the position
/// average filter P'_m = a P_m + (1 - a) mean(P_mi), the normal average filter (mean of the
/// n - 1 plane normals (P_m, P_mi, P_m(i+1)), each oriented outward), and an offset along the
/// outward (up) direction. Instead of the normal average filter the normals can come from plane
/// fits over a radius on the dense cloud (PCL NormalEstimation), which is what the plugin uses.
/// Online, every tick: the closest filtered point P_l to the tool X,
/// D = n_l . (X - P_l), and f = -k D n_l while D < 0, else zero.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rsoi/frvf/kd_tree.hpp"

namespace rsoi::frvf {

/// Which coordinates the position filter averages: the dissertation's choice (the height along
/// `up` only) or all three.
enum class PositionFilterMode : std::uint8_t { kHeight, kXyz };

/// Where the normals come from: the dissertation's average of the n - 1 triangle normals among
/// the n nearest downsampled points (kPlanes), or a least-squares plane through every point of
/// the dense cloud within `normal_radius_m` of the downsampled point (kPlaneFit, PCL's
/// NormalEstimation: the covariance's smallest eigenvector), or the normal of a second-order
/// polynomial fitted over that radius by moving least squares (kMls, PCL's MovingLeastSquares,
/// Gaussian weights): unlike the plane, the polynomial follows the hill's curvature, so the
/// radius can be large enough to average out block-matching error.
enum class NormalMethod : std::uint8_t { kPlanes, kPlaneFit, kMls };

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
  NormalMethod normal_method = NormalMethod::kPlanes;
  double normal_radius_m = 0.012;  ///< kPlaneFit, kMls: the fit's radius on the dense cloud
  /// Normals are turned toward this point (the camera, robot frame) when given, else toward `up`.
  std::optional<Eigen::Vector3d> viewpoint;
  double offset_m = 0.01;                         ///< wall offset along `up`
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< outward / local vertical, unit
};

/// The processed cloud: wall points (offset applied) and their unit outward normals.
struct Surface {
  std::vector<Eigen::Vector3d> points;   ///< filtered surface points, before the offset
  std::vector<Eigen::Vector3d> wall;     ///< points + offset * up
  std::vector<Eigen::Vector3d> normals;  ///< unit, outward (n . up > 0 unless exactly vertical)
  /// kPlaneFit, kMls: points with too few dense points within the radius, whose normal is `up`.
  std::size_t normal_fallbacks = 0;
};

/// PCL UniformSampling: the input point nearest each occupied cell's centre, in input order of
/// the chosen points. leaf_m <= 0 returns the input unchanged.
std::vector<Eigen::Vector3d> UniformDownsample(const std::vector<Eigen::Vector3d>& points, double leaf_m);

/// The indices of the points UniformDownsample keeps, ascending.
std::vector<int> UniformDownsampleIndices(const std::vector<Eigen::Vector3d>& points, double leaf_m);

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

/// Unit normals at `at` from PCL's NormalEstimation over `surface` (the dense cloud, searched
/// with a k-d tree within `radius_m`): the plane through the neighbourhood's centroid normal to
/// its covariance's smallest eigenvector. Each is turned toward `viewpoint` when given (as PCL's
/// flipNormalTowardsViewpoint), else toward `up`. A point with fewer than 3 neighbours gets `up`
/// and is counted in `fallbacks`. Throws std::invalid_argument when radius_m <= 0.
std::vector<Eigen::Vector3d> PlaneFitNormals(const std::vector<Eigen::Vector3d>& at,
                                             const std::vector<Eigen::Vector3d>& surface, double radius_m,
                                             const Eigen::Vector3d& up,
                                             const std::optional<Eigen::Vector3d>& viewpoint = std::nullopt,
                                             std::size_t* fallbacks = nullptr);

/// Unit normals at `surface[at]` of the second-order polynomial that PCL's MovingLeastSquares
/// fits over `surface` within `radius_m` (Gaussian weights of scale radius_m / 2), turned toward
/// `viewpoint` or `up` as PlaneFitNormals. A point with fewer than 6 neighbours (too few for
/// the polynomial) gets `up` and is counted in `fallbacks`. Throws std::invalid_argument when
/// radius_m <= 0 or an index is out of range.
std::vector<Eigen::Vector3d> MlsNormals(const std::vector<Eigen::Vector3d>& surface, const std::vector<int>& at,
                                        double radius_m, const Eigen::Vector3d& up,
                                        const std::optional<Eigen::Vector3d>& viewpoint = std::nullopt,
                                        std::size_t* fallbacks = nullptr);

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
