// The k-d tree against brute force: random, clustered, duplicated and surface-like clouds, with
// no hint, random hints and the previous answer as hint along a continuous path.
#include <random>

#include <gtest/gtest.h>

#include "rsoi/frvf/kd_tree.hpp"

namespace rsoi::frvf {
namespace {

std::vector<Eigen::Vector3d> Uniform(std::size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& x : p) x = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

// A height field like the phantom's, sampled on a jittered grid: the fixture's typical cloud.
std::vector<Eigen::Vector3d> Surface(std::size_t side, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 2e-4);
  std::vector<Eigen::Vector3d> p;
  for (std::size_t i = 0; i < side; ++i) {
    for (std::size_t j = 0; j < side; ++j) {
      const double x = 0.1 * static_cast<double>(i) / static_cast<double>(side),
                   y = 0.1 * static_cast<double>(j) / static_cast<double>(side);
      p.emplace_back(x + g(rng), y + g(rng), 0.02 * std::exp(-200.0 * (x - 0.05) * (x - 0.05)) + g(rng));
    }
  }
  return p;
}

void ExpectExact(const std::vector<Eigen::Vector3d>& pts, const KdTree& tree, const Eigen::Vector3d& q,
                 std::uint32_t hint) {
  const std::uint32_t got = tree.Nearest(q, hint);
  const std::uint32_t want = NearestBruteForce(pts, q);
  ASSERT_LT(got, pts.size());
  EXPECT_EQ((pts[got] - q).squaredNorm(), (pts[want] - q).squaredNorm()) << "hint " << hint;
}

TEST(KdTree, MatchesBruteForceOnRandomCloudsWithAnyHint) {
  std::mt19937_64 rng(1);
  for (const std::size_t n : {1u, 2u, 7u, 8u, 9u, 100u, 1000u, 20000u}) {
    const auto pts = Uniform(n, rng);
    const KdTree tree(pts);
    ASSERT_EQ(tree.size(), n);
    std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(n - 1));
    for (int k = 0; k < 300; ++k) {
      const Eigen::Vector3d q = Uniform(1, rng)[0] * 1.5;
      ExpectExact(pts, tree, q, KdTree::kNone);
      ExpectExact(pts, tree, q, pick(rng));
    }
  }
}

TEST(KdTree, MatchesBruteForceAlongAContinuousWarmStartedPath) {
  std::mt19937_64 rng(2);
  const auto pts = Surface(200, rng);
  const KdTree tree(pts);
  std::uint32_t hint = KdTree::kNone;
  for (int t = 0; t < 5000; ++t) {
    const double s = static_cast<double>(t) / 5000.0;
    const Eigen::Vector3d q(0.1 * s, 0.05 + 0.03 * std::sin(12.0 * s), 0.015 + 0.01 * std::cos(30.0 * s));
    const std::uint32_t got = tree.Nearest(q, hint);
    const std::uint32_t want = NearestBruteForce(pts, q);
    ASSERT_EQ((pts[got] - q).squaredNorm(), (pts[want] - q).squaredNorm()) << "tick " << t;
    hint = got;
  }
}

TEST(KdTree, HandlesDuplicatesAndCoplanarPoints) {
  std::vector<Eigen::Vector3d> pts(500, Eigen::Vector3d(0.01, 0.02, 0.03));
  for (int i = 0; i < 500; ++i) pts.emplace_back(0.001 * (i % 25), 0.001 * (i / 25), 0.0);
  const KdTree tree(pts);
  std::mt19937_64 rng(3);
  for (int k = 0; k < 500; ++k) ExpectExact(pts, tree, Uniform(1, rng)[0], static_cast<std::uint32_t>(k));
}

TEST(KdTree, EmptyTreeAnswersNone) {
  const KdTree tree(std::vector<Eigen::Vector3d>{});
  EXPECT_TRUE(tree.empty());
  EXPECT_EQ(tree.Nearest(Eigen::Vector3d::Zero()), KdTree::kNone);
  EXPECT_EQ(NearestBruteForce({}, Eigen::Vector3d::Zero()), KdTree::kNone);
}

}  // namespace
}  // namespace rsoi::frvf
