// FRVF force query at N = 1k, 10k, 100k points: this project's warm-started k-d tree (the
// plugin's per-tick call), the same tree without the hint, PCL's KdTreeFLANN (k = 1), and the
// dissertation's method (the distance to every point, quicksort, take the first). The tool moves
// continuously over the surface (50 um per query, as at 5 cm/s and 1 kHz). And the offline
// build of a wall (off the control loop) from a demo-sized cloud with each normal method.
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include "rsoi/frvf/fixture.hpp"

namespace {

namespace frvf = rsoi::frvf;

frvf::Surface MakeSurface(std::size_t n) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 0.1);
  std::normal_distribution<double> g(0.0, 3e-4);
  frvf::Surface s;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng);
    const double z = 0.02 * std::exp(-((x - 0.05) * (x - 0.05) + (y - 0.05) * (y - 0.05)) / (2 * 0.02 * 0.02)) + g(rng);
    s.points.emplace_back(x, y, z);
    s.wall.emplace_back(x, y, z + 0.01);
    s.normals.emplace_back(Eigen::Vector3d::UnitZ());
  }
  return s;
}

// A continuous path over the wall: a Lissajous curve, 50 um per step.
struct Path {
  std::vector<Eigen::Vector3d> q;
  Path() {
    Eigen::Vector3d prev(0.05, 0.05, 0.025);
    double t = 0.0;
    while (q.size() < 20000) {
      const Eigen::Vector3d p(0.05 + 0.04 * std::sin(t), 0.05 + 0.04 * std::sin(1.7 * t),
                              0.025 + 0.005 * std::sin(5 * t));
      t += 1e-4;
      if ((p - prev).norm() >= 5e-5) {
        q.push_back(p);
        prev = p;
      }
    }
  }
};

const Path& ThePath() {
  static const Path p;
  return p;
}

void BM_FrvfQueryWarmStarted(benchmark::State& state) {
  const frvf::Fixture fixture(MakeSurface(static_cast<std::size_t>(state.range(0))), 160.0, 0.004);
  const auto& path = ThePath().q;
  std::size_t i = 0;
  std::uint32_t hint = frvf::KdTree::kNone;
  for (auto _ : state) {
    const frvf::Contact c = fixture.Query(path[i], hint);
    hint = c.closest;
    benchmark::DoNotOptimize(c);
    i = (i + 1) % path.size();
  }
}

void BM_KdTreeNoHint(benchmark::State& state) {
  const frvf::Surface s = MakeSurface(static_cast<std::size_t>(state.range(0)));
  const frvf::KdTree tree(s.wall);
  const auto& path = ThePath().q;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tree.Nearest(path[i]));
    i = (i + 1) % path.size();
  }
}

void BM_PclKdTreeFlann(benchmark::State& state) {
  const frvf::Surface s = MakeSurface(static_cast<std::size_t>(state.range(0)));
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : s.wall)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  const auto& path = ThePath().q;
  std::size_t i = 0;
  pcl::Indices idx(1);
  std::vector<float> d2(1);
  for (auto _ : state) {
    const auto& q = path[i];
    tree.nearestKSearch(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())),
                        1, idx, d2);
    benchmark::DoNotOptimize(idx.data());
    i = (i + 1) % path.size();
  }
}

void BM_SortAll(benchmark::State& state) {
  const frvf::Surface s = MakeSurface(static_cast<std::size_t>(state.range(0)));
  const auto& path = ThePath().q;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(frvf::NearestBySortingAll(s.wall, path[i]));
    i = (i + 1) % path.size();
  }
}

}  // namespace

// The wall built from a 1,000-point, 40 x 50 mm patch of the hill (the demo's cloud is 956 points),
// 3 mm cell: the normal method's cost is paid once per cloud, on the plugin's worker.
void BM_FrvfBuild(benchmark::State& state) {
  std::vector<Eigen::Vector3d> cloud;
  for (const auto& p : MakeSurface(5000).points) {
    if (p.x() > 0.03 && p.x() < 0.08 && p.y() > 0.03 && p.y() < 0.07) cloud.push_back(p);
  }
  frvf::OfflineParams params;
  params.leaf_m = 0.003;
  params.normal_method = static_cast<frvf::NormalMethod>(state.range(0));
  params.normal_radius_m = 0.012;
  for (auto _ : state) benchmark::DoNotOptimize(frvf::Process(cloud, params));
  state.SetLabel(std::to_string(cloud.size()) + " points, " +
                 (state.range(0) == 0   ? "planes"
                  : state.range(0) == 1 ? "plane_fit"
                                        : "mls"));
}

BENCHMARK(BM_FrvfQueryWarmStarted)->Arg(1000)->Arg(10000)->Arg(100000);
BENCHMARK(BM_KdTreeNoHint)->Arg(1000)->Arg(10000)->Arg(100000);
BENCHMARK(BM_PclKdTreeFlann)->Arg(1000)->Arg(10000)->Arg(100000);
BENCHMARK(BM_SortAll)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrvfBuild)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
