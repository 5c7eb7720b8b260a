#include "rsoi/frvf/kd_tree.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace rsoi::frvf {

KdTree::KdTree(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() >= std::size_t{kNone}) throw std::invalid_argument("KdTree: too many points");
  const auto n = static_cast<std::uint32_t>(points.size());
  original_index_.resize(n);
  std::iota(original_index_.begin(), original_index_.end(), 0u);
  pts_ = points;
  if (n == 0) return;
  nodes_.reserve(2 * (n / kLeafSize + 1));
  Build(0, n, 0);
  // Build permuted original_index_ alongside; apply it to the points once at the end.
  for (std::uint32_t i = 0; i < n; ++i) pts_[i] = points[original_index_[i]];
  position_of_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) position_of_[original_index_[i]] = i;
}

std::uint32_t KdTree::Build(std::uint32_t begin, std::uint32_t end, int depth) {
  const auto id = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::uint32_t i = begin; i < end; ++i) {
    lo = lo.cwiseMin(pts_[original_index_[i]]);
    hi = hi.cwiseMax(pts_[original_index_[i]]);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (end - begin <= kLeafSize || depth >= kMaxDepth - 1) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const std::uint32_t mid = begin + (end - begin) / 2;
  auto first = original_index_.begin();
  std::nth_element(first + begin, first + mid, first + end,
                   [&](std::uint32_t a, std::uint32_t b) { return pts_[a][axis] < pts_[b][axis]; });
  const std::uint32_t left = Build(begin, mid, depth + 1);
  const std::uint32_t right = Build(mid, end, depth + 1);
  Node& node = nodes_[id];
  node.leaf = false;
  node.left = left;
  node.right = right;
  return id;
}

std::uint32_t KdTree::Nearest(const Eigen::Vector3d& q, std::uint32_t hint) const {
  if (pts_.empty()) return kNone;
  std::uint32_t best = hint < position_of_.size() ? position_of_[hint] : 0u;
  double best_d2 = (pts_[best] - q).squaredNorm();
  struct Pending {
    std::uint32_t node;
    double lower_d2;
  };
  Pending stack[kMaxDepth + 1];
  int top = 0;
  stack[top++] = {0u, BoxDistance2(nodes_[0], q)};
  while (top > 0) {
    const Pending p = stack[--top];
    if (p.lower_d2 >= best_d2) continue;
    const Node* node = &nodes_[p.node];
    bool pruned = false;
    while (!node->leaf) {
      const double dl = BoxDistance2(nodes_[node->left], q), dr = BoxDistance2(nodes_[node->right], q);
      const bool left_first = dl <= dr;
      const std::uint32_t near = left_first ? node->left : node->right;
      const std::uint32_t far = left_first ? node->right : node->left;
      const double near_d2 = left_first ? dl : dr, far_d2 = left_first ? dr : dl;
      if (far_d2 < best_d2) stack[top++] = {far, far_d2};
      if (near_d2 >= best_d2) {
        pruned = true;
        break;
      }
      node = &nodes_[near];
    }
    if (pruned) continue;
    for (std::uint32_t i = node->begin; i < node->end; ++i) {
      const double d2 = (pts_[i] - q).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = i;
      }
    }
  }
  return original_index_[best];
}

std::uint32_t NearestBruteForce(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& q) {
  std::uint32_t best = KdTree::kNone;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d2 = (points[i] - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<std::uint32_t>(i);
    }
  }
  return best;
}

}  // namespace rsoi::frvf
