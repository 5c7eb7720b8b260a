#pragma once
/// @file
/// An exact nearest-neighbour k-d tree for the 1 kHz force query of the point-cloud virtual
/// fixture. Built once per cloud (outside the control loop); a query never allocates and accepts
/// a warm-start hint (the previous tick's answer): the hint's distance is an upper bound on the
/// answer, so the search prunes from its first node. The result is exact whatever the hint.
///
/// Why not PCL's KdTreeFLANN here: it is used for the offline neighbour search, but one FLANN
/// query costs ~3.6 us at 100k points on this machine, most of it per-call overhead (vectors
/// for the result, virtual dispatch); this flat tree answers in a fraction of that.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace rsoi::frvf {

class KdTree {
 public:
  static constexpr std::uint32_t kNone = 0xffffffffu;

  KdTree() = default;
  /// Builds over `points` (copied, reordered internally). Empty input gives an empty tree.
  explicit KdTree(const std::vector<Eigen::Vector3d>& points);

  /// Index (into the constructor's `points`) of the nearest point to `q`; kNone if empty.
  /// `hint` is any index (e.g. the previous answer) or kNone. On ties any of the nearest points
  /// may be returned; its distance is always the minimum. Never allocates.
  std::uint32_t Nearest(const Eigen::Vector3d& q, std::uint32_t hint = kNone) const;

  std::size_t size() const { return original_index_.size(); }
  bool empty() const { return original_index_.empty(); }

 private:
  // Each node keeps the bounding box of its points: the box distance, not the split plane's, is
  // what prunes when the tool hovers millimetres above a dense surface (a split-plane bound sees
  // only the lateral offset and would visit every point under the ball of radius "height").
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero();
    Eigen::Vector3d hi = Eigen::Vector3d::Zero();
    std::uint32_t begin = 0;  // leaf: range in pts_
    std::uint32_t end = 0;
    std::uint32_t left = 0;  // inner: the children
    std::uint32_t right = 0;
    bool leaf = true;
  };
  static double BoxDistance2(const Node& n, const Eigen::Vector3d& q) {
    return (q.cwiseMax(n.lo).cwiseMin(n.hi) - q).squaredNorm();
  }
  std::uint32_t Build(std::uint32_t begin, std::uint32_t end, int depth);

  static constexpr std::uint32_t kLeafSize = 8;
  static constexpr int kMaxDepth = 64;
  std::vector<Eigen::Vector3d> pts_;           // reordered points
  std::vector<std::uint32_t> original_index_;  // pts_[i] is points[original_index_[i]]
  std::vector<std::uint32_t> position_of_;     // inverse: original index -> position in pts_
  std::vector<Node> nodes_;
};

/// Brute force, for tests: index of the nearest point (lowest index on ties); kNone if empty.
std::uint32_t NearestBruteForce(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& q);

}  // namespace rsoi::frvf
