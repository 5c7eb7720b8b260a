#include "rsoi/frvf/fixture.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include <pcl/features/normal_3d.h>
#include <pcl/filters/uniform_sampling.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>

namespace rsoi::frvf {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const std::vector<Eigen::Vector3d>& points) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const auto& p : points) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  return cloud;
}

}  // namespace

std::vector<int> UniformDownsampleIndices(const std::vector<Eigen::Vector3d>& points, double leaf_m) {
  std::vector<int> kept;
  if (!(leaf_m > 0.0) || points.empty()) {
    kept.resize(points.size());
    std::iota(kept.begin(), kept.end(), 0);
    return kept;
  }
  // UniformSampling is a Filter (not a FilterIndices): the kept points are the complement of
  // its removed indices, which lets us return the original double coordinates, not float copies.
  pcl::UniformSampling<pcl::PointXYZ> sampler(true);
  sampler.setInputCloud(ToPcl(points));
  sampler.setRadiusSearch(leaf_m);
  pcl::PointCloud<pcl::PointXYZ> filtered;
  sampler.filter(filtered);
  std::vector<char> removed(points.size(), 0);
  for (const int i : *sampler.getRemovedIndices()) removed[static_cast<std::size_t>(i)] = 1;
  kept.reserve(filtered.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!removed[i]) kept.push_back(static_cast<int>(i));
  }
  if (kept.size() != filtered.size()) throw std::logic_error("UniformSampling: kept and removed indices disagree");
  return kept;
}

std::vector<Eigen::Vector3d> UniformDownsample(const std::vector<Eigen::Vector3d>& points, double leaf_m) {
  if (!(leaf_m > 0.0) || points.empty()) return points;
  std::vector<Eigen::Vector3d> out;
  const std::vector<int> kept = UniformDownsampleIndices(points, leaf_m);
  out.reserve(kept.size());
  for (const int i : kept) out.push_back(points[static_cast<std::size_t>(i)]);
  return out;
}

double LeafForCount(const std::vector<Eigen::Vector3d>& points, std::size_t target) {
  if (points.empty() || target >= points.size()) return 0.0;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  double small = 1e-6, large = std::max(1e-5, 2.0 * (hi - lo).norm());
  double best = large;
  std::size_t best_err = points.size();
  for (int it = 0; it < 40; ++it) {
    const double mid = std::sqrt(small * large);
    const std::size_t count = UniformDownsample(points, mid).size();
    const std::size_t err = count > target ? count - target : target - count;
    if (err < best_err) {
      best_err = err;
      best = mid;
    }
    if (count == target) break;
    (count > target ? small : large) = mid;
  }
  return best;
}

std::vector<std::vector<int>> NearestNeighbours(const std::vector<Eigen::Vector3d>& points, int n) {
  if (n < 2)
    throw std::invalid_argument("neighbours: expected n >= 2 (two neighbours make a plane), got " + std::to_string(n));
  if (points.size() < static_cast<std::size_t>(n) + 1) {
    throw std::invalid_argument("the cloud has " + std::to_string(points.size()) + " points, fewer than n + 1 = " +
                                std::to_string(n + 1) + " needed for " + std::to_string(n) + " neighbours");
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  const auto cloud = ToPcl(points);
  tree.setInputCloud(cloud);
  std::vector<std::vector<int>> out(points.size());
  pcl::Indices idx;
  std::vector<float> d2;
  for (std::size_t i = 0; i < points.size(); ++i) {
    tree.nearestKSearch((*cloud)[i], n + 1, idx, d2);  // sorted by distance, itself (usually) first
    auto& row = out[i];
    row.reserve(static_cast<std::size_t>(n));
    for (const int j : idx) {
      if (j != static_cast<int>(i) && row.size() < static_cast<std::size_t>(n)) row.push_back(j);
    }
  }
  return out;
}

std::vector<Eigen::Vector3d> PositionFilter(const std::vector<Eigen::Vector3d>& points,
                                            const std::vector<std::vector<int>>& neighbours, double alpha,
                                            PositionFilterMode mode, const Eigen::Vector3d& up) {
  std::vector<Eigen::Vector3d> out(points.size());
  for (std::size_t m = 0; m < points.size(); ++m) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const int j : neighbours[m]) mean += points[static_cast<std::size_t>(j)];
    mean /= static_cast<double>(neighbours[m].size());
    const Eigen::Vector3d averaged = alpha * points[m] + (1.0 - alpha) * mean;
    out[m] = mode == PositionFilterMode::kXyz ? averaged : points[m] + up * up.dot(averaged - points[m]);
  }
  return out;
}

std::vector<Eigen::Vector3d> Normals(const std::vector<Eigen::Vector3d>& points,
                                     const std::vector<std::vector<int>>& neighbours, bool average,
                                     const Eigen::Vector3d& up, bool area_weighted) {
  std::vector<Eigen::Vector3d> out(points.size());
  for (std::size_t m = 0; m < points.size(); ++m) {
    const auto& nb = neighbours[m];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i + 1 < nb.size(); ++i) {
      const Eigen::Vector3d a = points[static_cast<std::size_t>(nb[i])] - points[m];
      const Eigen::Vector3d b = points[static_cast<std::size_t>(nb[i + 1])] - points[m];
      Eigen::Vector3d n = a.cross(b);
      const double len = n.norm();
      if (!(len > 1e-9 * a.norm() * b.norm())) continue;  // collinear: this plane says nothing
      if (!area_weighted) n /= len;
      sum += n.dot(up) < 0.0 ? -n : n;
      if (!average) break;  // the first (nearest) plane that exists
    }
    const double len = sum.norm();
    out[m] = len > 1e-12 ? Eigen::Vector3d(sum / len) : up;
  }
  return out;
}

std::vector<Eigen::Vector3d> PlaneFitNormals(const std::vector<Eigen::Vector3d>& at,
                                             const std::vector<Eigen::Vector3d>& surface, double radius_m,
                                             const Eigen::Vector3d& up, const std::optional<Eigen::Vector3d>& viewpoint,
                                             std::size_t* fallbacks) {
  if (!(radius_m > 0.0))
    throw std::invalid_argument("normal radius: expected a number > 0, got " + std::to_string(radius_m));
  std::vector<Eigen::Vector3d> out(at.size(), up);
  if (fallbacks) *fallbacks = 0;
  if (at.empty()) return out;
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(ToPcl(at));
  estimation.setSearchSurface(ToPcl(surface));
  estimation.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  estimation.setRadiusSearch(radius_m);
  if (viewpoint) {
    estimation.setViewPoint(static_cast<float>(viewpoint->x()), static_cast<float>(viewpoint->y()),
                            static_cast<float>(viewpoint->z()));
  }
  pcl::PointCloud<pcl::Normal> normals;
  estimation.compute(normals);
  for (std::size_t i = 0; i < at.size(); ++i) {
    const Eigen::Vector3d n = normals[i].getNormalVector3fMap().cast<double>();
    if (!n.allFinite() || !(n.norm() > 0.5)) {  // PCL writes NaN for fewer than 3 neighbours
      if (fallbacks) ++*fallbacks;
      continue;
    }
    // Without a viewpoint PCL turned it toward the frame's origin; turn it toward `up` instead.
    const Eigen::Vector3d toward = viewpoint ? Eigen::Vector3d(*viewpoint - at[i]) : up;
    out[i] = (n.dot(toward) < 0.0 ? -n : n).normalized();
  }
  return out;
}

std::vector<Eigen::Vector3d> MlsNormals(const std::vector<Eigen::Vector3d>& surface, const std::vector<int>& at,
                                        double radius_m, const Eigen::Vector3d& up,
                                        const std::optional<Eigen::Vector3d>& viewpoint, std::size_t* fallbacks) {
  if (!(radius_m > 0.0))
    throw std::invalid_argument("normal radius: expected a number > 0, got " + std::to_string(radius_m));
  for (const int i : at) {
    if (i < 0 || static_cast<std::size_t>(i) >= surface.size())
      throw std::invalid_argument("MLS normals: index " + std::to_string(i) + " outside a cloud of " +
                                  std::to_string(surface.size()) + " points");
  }
  std::vector<Eigen::Vector3d> out(at.size(), up);
  if (fallbacks) *fallbacks = 0;
  if (at.empty()) return out;
  pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointNormal> mls;
  mls.setInputCloud(ToPcl(surface));
  mls.setIndices(std::make_shared<pcl::Indices>(at.begin(), at.end()));
  mls.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  mls.setSearchRadius(radius_m);
  mls.setSqrGaussParam(radius_m * radius_m / 4.0);
  mls.setPolynomialOrder(2);
  mls.setComputeNormals(true);
  pcl::PointCloud<pcl::PointNormal> fitted;
  mls.process(fitted);
  // Output point k belongs to input point corresponding[k]; points MLS skipped keep `up`.
  std::vector<std::size_t> slot(surface.size(), at.size());
  for (std::size_t i = 0; i < at.size(); ++i) slot[static_cast<std::size_t>(at[i])] = i;
  std::vector<char> done(at.size(), 0);
  const auto& corresponding = mls.getCorrespondingIndices()->indices;
  for (std::size_t k = 0; k < fitted.size() && k < corresponding.size(); ++k) {
    const std::size_t i = slot[static_cast<std::size_t>(corresponding[k])];
    const Eigen::Vector3d n = fitted[k].getNormalVector3fMap().cast<double>();
    if (i >= at.size() || !n.allFinite() || !(n.norm() > 0.5)) continue;
    const Eigen::Vector3d toward =
        viewpoint ? Eigen::Vector3d(*viewpoint - surface[static_cast<std::size_t>(at[i])]) : up;
    out[i] = (n.dot(toward) < 0.0 ? -n : n).normalized();
    done[i] = 1;
  }
  if (fallbacks) *fallbacks = static_cast<std::size_t>(std::count(done.begin(), done.end(), 0));
  return out;
}

Surface Process(const std::vector<Eigen::Vector3d>& cloud, const OfflineParams& params) {
  Surface s;
  const Eigen::Vector3d up = params.up.normalized();
  const std::vector<int> kept = UniformDownsampleIndices(cloud, params.leaf_m);
  std::vector<Eigen::Vector3d> sampled;
  sampled.reserve(kept.size());
  for (const int i : kept) sampled.push_back(cloud[static_cast<std::size_t>(i)]);
  const auto neighbours = NearestNeighbours(sampled, params.neighbours);
  s.points =
      params.position_filter ? PositionFilter(sampled, neighbours, params.alpha, params.position_mode, up) : sampled;
  if (params.normal_method == NormalMethod::kPlaneFit) {
    s.normals = PlaneFitNormals(s.points, cloud, params.normal_radius_m, up, params.viewpoint, &s.normal_fallbacks);
  } else if (params.normal_method == NormalMethod::kMls) {
    // At the sampled points as measured: the position filter moved them by a fraction of a mm
    // along up, over which the normal does not change.
    s.normals = MlsNormals(cloud, kept, params.normal_radius_m, up, params.viewpoint, &s.normal_fallbacks);
  } else {
    s.normals = Normals(s.points, neighbours, params.normal_filter, up, params.area_weighted);
  }
  s.wall.reserve(s.points.size());
  for (const auto& p : s.points) s.wall.push_back(p + params.offset_m * up);
  return s;
}

double MaxStableStiffness(double device_damping_ns_per_m, double period_s) {
  return 2.0 * device_damping_ns_per_m / period_s;
}

Fixture::Fixture(Surface surface, double stiffness_n_per_m, double edge_margin_m)
    : surface_(std::move(surface)), tree_(surface_.wall), k_(stiffness_n_per_m), edge_margin_m_(edge_margin_m) {}

Contact Fixture::Query(const Eigen::Vector3d& x, std::uint32_t hint) const {
  Contact c;
  c.closest = tree_.Nearest(x, hint);
  if (c.closest == KdTree::kNone) return c;
  const Eigen::Vector3d& p = surface_.wall[c.closest];
  const Eigen::Vector3d& n = surface_.normals[c.closest];
  c.distance = n.dot(x - p);
  const double lateral = ((x - p) - c.distance * n).norm();
  c.inside = c.distance < 0.0 && lateral <= edge_margin_m_;
  if (c.inside) c.force = -k_ * c.distance * n;
  return c;
}

std::uint32_t NearestBySortingAll(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& x) {
  std::vector<std::pair<double, std::uint32_t>> d(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) d[i] = {(points[i] - x).norm(), static_cast<std::uint32_t>(i)};
  std::sort(d.begin(), d.end());
  return d.empty() ? KdTree::kNone : d.front().second;
}

}  // namespace rsoi::frvf
