// The offline filters and the online force on clouds whose answers are known.
#include <cmath>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include "rsoi/frvf/fixture.hpp"

namespace rsoi::frvf {
namespace {

// A grid on the plane z = slope * x, step h, with optional height noise.
std::vector<Eigen::Vector3d> Plane(int side, double h, double slope, double noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      const double x = h * i, y = h * j;
      p.emplace_back(x, y, slope * x + (noise > 0 ? noise * g(rng) : 0.0));
    }
  }
  return p;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST(Frvf, NormalsOfATiltedPlaneAreExactAndOutward) {
  const auto pts = Plane(20, 0.001, 0.5, 0.0, 1);
  for (const bool average : {false, true}) {
    const auto n = Normals(pts, NearestNeighbours(pts, 6), average, Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d truth = Eigen::Vector3d(-0.5, 0.0, 1.0).normalized();
    for (const auto& v : n) ASSERT_LT(AngleDeg(v, truth), 1e-6);
  }
}

TEST(Frvf, NormalFilterReducesTheNormalErrorOnANoisyPlane) {
  const auto pts = Plane(40, 0.001, 0.0, 1e-4, 2);
  const auto nb = NearestNeighbours(pts, 6);
  double raw = 0.0, filtered = 0.0;
  const auto n0 = Normals(pts, nb, false, Eigen::Vector3d::UnitZ());
  const auto n1 = Normals(pts, nb, true, Eigen::Vector3d::UnitZ());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    raw += AngleDeg(n0[i], Eigen::Vector3d::UnitZ());
    filtered += AngleDeg(n1[i], Eigen::Vector3d::UnitZ());
  }
  EXPECT_LT(filtered, 0.7 * raw);
}

TEST(Frvf, PlaneFitNormalsOfATiltedPlaneAreExactAndFaceTheViewpoint) {
  const auto pts = Plane(20, 0.001, 0.5, 0.0, 1);
  const Eigen::Vector3d truth = Eigen::Vector3d(-0.5, 0.0, 1.0).normalized();
  std::size_t fallbacks = 99;
  for (const auto& v : PlaneFitNormals(pts, pts, 0.003, Eigen::Vector3d::UnitZ(), std::nullopt, &fallbacks)) {
    ASSERT_LT(AngleDeg(v, truth), 1e-3);  // PCL fits in float
  }
  EXPECT_EQ(fallbacks, 0u);
  // A viewpoint below the plane turns every normal toward it, i.e. down.
  for (const auto& v : PlaneFitNormals(pts, pts, 0.003, Eigen::Vector3d::UnitZ(), Eigen::Vector3d(0.01, 0.01, -1.0))) {
    ASSERT_LT(AngleDeg(v, -truth), 1e-3);
  }
}

TEST(Frvf, PlaneFitNormalsOverADenseCloudBeatTheNormalFilterOnANoisyDome) {
  // A dome z = 0.01 - (x^2 + y^2) / 0.1 sampled every 0.5 mm with 0.2 mm height noise; normals
  // at a 3 mm downsampling of it, against the true ones.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 2e-4);
  std::vector<Eigen::Vector3d> dense;
  for (int i = -40; i <= 40; ++i) {
    for (int j = -40; j <= 40; ++j) {
      const double x = 0.0005 * i, y = 0.0005 * j;
      dense.emplace_back(x, y, 0.01 - (x * x + y * y) / 0.1 + g(rng));
    }
  }
  const auto truth = [](const Eigen::Vector3d& p) { return Eigen::Vector3d(p.x() / 0.05, p.y() / 0.05, 1.0); };
  const auto pts = UniformDownsample(dense, 0.003);
  const auto planes = Normals(pts, NearestNeighbours(pts, 6), true, Eigen::Vector3d::UnitZ(), true);
  std::size_t fallbacks = 99;
  const auto fit = PlaneFitNormals(pts, dense, 0.004, Eigen::Vector3d::UnitZ(), std::nullopt, &fallbacks);
  EXPECT_EQ(fallbacks, 0u);
  double e_planes = 0.0, e_fit = 0.0, worst_fit = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    e_planes += AngleDeg(planes[i], truth(pts[i])) / static_cast<double>(pts.size());
    const double e = AngleDeg(fit[i], truth(pts[i]));
    e_fit += e / static_cast<double>(pts.size());
    worst_fit = std::max(worst_fit, e);
  }
  EXPECT_LT(e_fit, 0.5 * e_planes) << e_fit << " vs " << e_planes;
  EXPECT_LT(e_fit, 3.0);
  EXPECT_LT(worst_fit, 10.0);
  // MLS at the same points (a second-order polynomial over the same radius) also beats the filter.
  const auto mls = MlsNormals(dense, UniformDownsampleIndices(dense, 0.003), 0.004, Eigen::Vector3d::UnitZ(),
                              std::nullopt, &fallbacks);
  EXPECT_EQ(fallbacks, 0u);
  double e_mls = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i)
    e_mls += AngleDeg(mls[i], truth(pts[i])) / static_cast<double>(pts.size());
  EXPECT_LT(e_mls, 0.5 * e_planes) << e_mls << " vs " << e_planes;
}

TEST(Frvf, PlaneFitNormalsWithoutNeighboursFallBackToUpAndAreCounted) {
  const std::vector<Eigen::Vector3d> lonely{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  std::size_t fallbacks = 0;
  const auto n = PlaneFitNormals(lonely, lonely, 0.01, Eigen::Vector3d::UnitZ(), std::nullopt, &fallbacks);
  EXPECT_EQ(fallbacks, 3u);
  for (const auto& v : n) EXPECT_EQ(v, Eigen::Vector3d::UnitZ());
  try {
    (void)PlaneFitNormals(lonely, lonely, 0.0, Eigen::Vector3d::UnitZ());
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "normal radius: expected a number > 0, got 0.000000");
  }
}

TEST(Frvf, PositionFilterInHeightModeMovesPointsAlongUpOnly) {
  const auto pts = Plane(15, 0.001, 0.0, 2e-4, 3);
  const auto nb = NearestNeighbours(pts, 6);
  const auto f = PositionFilter(pts, nb, 0.25, PositionFilterMode::kHeight, Eigen::Vector3d::UnitZ());
  double var_before = 0.0, var_after = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(f[i].x(), pts[i].x());
    EXPECT_EQ(f[i].y(), pts[i].y());
    var_before += pts[i].z() * pts[i].z();
    var_after += f[i].z() * f[i].z();
  }
  EXPECT_LT(var_after, 0.5 * var_before);
  // alpha = 1 keeps the points.
  const auto same = PositionFilter(pts, nb, 1.0, PositionFilterMode::kXyz, Eigen::Vector3d::UnitZ());
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(same[i], pts[i]);
}

TEST(Frvf, UniformDownsampleKeepsOnePointPerCellAndLeafForCountHitsTheTarget) {
  const auto pts = Plane(50, 0.0005, 0.0, 0.0, 4);  // 2,500 points over 25 mm
  const auto s = UniformDownsample(pts, 0.0025);
  EXPECT_GT(s.size(), 50u);
  EXPECT_LT(s.size(), 200u);
  for (const std::size_t target : {8u, 30u, 220u, 1000u}) {
    const auto n = UniformDownsample(pts, LeafForCount(pts, target)).size();
    EXPECT_NEAR(static_cast<double>(n), static_cast<double>(target), 0.15 * static_cast<double>(target) + 2.0);
  }
  EXPECT_EQ(UniformDownsample(pts, 0.0).size(), pts.size());
}

TEST(Frvf, ForceIsAUnilateralSpringOnTheOffsetWall) {
  OfflineParams params;
  params.offset_m = 0.01;
  Fixture fixture(Process(Plane(30, 0.001, 0.0, 0.0, 5), params), 160.0, 0.002);
  // Above the wall (z > 0.01): no force.
  Contact c = fixture.Query(Eigen::Vector3d(0.015, 0.015, 0.012), KdTree::kNone);
  EXPECT_FALSE(c.inside);
  EXPECT_EQ(c.force, Eigen::Vector3d::Zero());
  EXPECT_NEAR(c.distance, 0.002, 1e-12);
  // 3 mm below the wall: f = -k D n = 160 * 0.003 up.
  c = fixture.Query(Eigen::Vector3d(0.015, 0.015, 0.007), c.closest);
  EXPECT_TRUE(c.inside);
  EXPECT_NEAR(c.force.z(), 0.48, 1e-9);
  EXPECT_NEAR(c.force.head<2>().norm(), 0.0, 1e-12);
  // Below the wall's plane but beyond the footprint (lateral > margin): outside the region.
  c = fixture.Query(Eigen::Vector3d(0.045, 0.015, 0.007), c.closest);
  EXPECT_FALSE(c.inside);
  EXPECT_EQ(c.force, Eigen::Vector3d::Zero());
}

TEST(Frvf, StiffnessBoundIsTwiceTheDampingOverThePeriod) {
  EXPECT_DOUBLE_EQ(MaxStableStiffness(0.5, 0.001), 1000.0);
  EXPECT_DOUBLE_EQ(MaxStableStiffness(0.08, 0.001), 160.0);
}

TEST(Frvf, ProcessRefusesACloudTooSmallForTheNeighbourCount) {
  OfflineParams params;
  try {
    (void)Process(Plane(2, 0.001, 0.0, 0.0, 6), params);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "the cloud has 4 points, fewer than n + 1 = 7 needed for 6 neighbours");
  }
}

TEST(Frvf, SortAllFindsTheSameNearestPointAsTheTree) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 0.03);
  const auto pts = Plane(30, 0.001, 0.2, 1e-4, 7);
  const KdTree tree(pts);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    EXPECT_EQ((pts[NearestBySortingAll(pts, q)] - q).squaredNorm(), (pts[tree.Nearest(q)] - q).squaredNorm());
  }
}

}  // namespace
}  // namespace rsoi::frvf
