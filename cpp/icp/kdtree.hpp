#pragma once
// KD-tree over a fixed point set: bounded nearest-neighbour and k-nearest queries.
//
// Built on nanoflann (Debian libnanoflann-dev, header-only, kept out of this header).
// Why nanoflann rather than PCL's FLANN KD-tree: it is exact, header-only, needs no
// copy of the points (it reads our N x 3 matrix through an adaptor) and its queries
// were measured 1.7-3.4x faster than FLANN's (PCL PR #6438, quoted in REFERENCES.md).
// Our own twist for ICP: the nearest-neighbour query starts with the correspondence
// cut as its search radius, so branches farther than max_distance are never visited
// (the unbounded searches small_gicp #134 complains about on low overlap), and
// nearest_two() gives the gap to the second-nearest point, which lets ICP skip searches
// that provably cannot change (see icp.cpp).
#include <memory>
#include <vector>

#include "icp/point_types.hpp"

namespace posemotion::icp {

class KdTree {
 public:
  // Keeps a reference to `points`: they must outlive the tree and stay unchanged.
  explicit KdTree(const Points& points, int leaf_size = 10);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  Eigen::Index size() const;

  // Index of the nearest point within sqrt(max_distance_sq) of q, or -1; its squared
  // distance in *distance_sq.
  Eigen::Index nearest(const Eigen::Vector3d& q, double max_distance_sq, double* distance_sq) const;

  // Nearest point within the cut (index, or -1) and the squared distances of the nearest
  // and the second nearest; *second_sq = max_distance_sq when no second point is within
  // the cut (so it is always a lower bound of the second-nearest distance).
  Eigen::Index nearest_two(const Eigen::Vector3d& q, double max_distance_sq, double* first_sq, double* second_sq) const;

  // The k nearest points (fewer when the set is smaller), nearest first.
  void knn(const Eigen::Vector3d& q, int k, std::vector<Eigen::Index>& indices,
           std::vector<double>& distances_sq) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace posemotion::icp
