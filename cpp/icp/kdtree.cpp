#include "icp/kdtree.hpp"

#include <nanoflann.hpp>

namespace posemotion::icp {
namespace {

// nanoflann's dataset adaptor over the rows of a Points matrix (no copy).
struct PointsAdaptor {
  const Points& points;
  size_t kdtree_get_point_count() const { return static_cast<size_t>(points.rows()); }
  double kdtree_get_pt(size_t i, size_t dim) const {
    return points(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(dim));
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

// Result set keeping only the nearest point, with the correspondence cut as its
// initial worst distance: nanoflann prunes every cell farther than the cut.
struct BoundedNearest {
  double worst;
  size_t index = static_cast<size_t>(-1);
  explicit BoundedNearest(double max_distance_sq) : worst(max_distance_sq) {}
  bool full() const { return index != static_cast<size_t>(-1); }
  bool addPoint(double dist, size_t i) {
    if (dist < worst) {
      worst = dist;
      index = i;
    }
    return true;
  }
  double worstDist() const { return worst; }
};

// Result set keeping the two nearest points within the cut.
struct BoundedTwoNearest {
  double first, second;
  size_t index = static_cast<size_t>(-1);
  explicit BoundedTwoNearest(double max_distance_sq) : first(max_distance_sq), second(max_distance_sq) {}
  bool full() const { return index != static_cast<size_t>(-1); }
  bool addPoint(double dist, size_t i) {
    if (dist < first) {
      second = first;
      first = dist;
      index = i;
    } else if (dist < second) {
      second = dist;
    }
    return true;
  }
  double worstDist() const { return second; }
};

using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>, PointsAdaptor, 3, size_t>;
}  // namespace

struct KdTree::Impl {
  PointsAdaptor adaptor;
  Tree tree;
  Impl(const Points& points, int leaf_size)
      : adaptor{points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<size_t>(leaf_size))) {}
};

KdTree::KdTree(const Points& points, int leaf_size) : impl_(std::make_unique<Impl>(points, leaf_size)) {}
KdTree::~KdTree() = default;

Eigen::Index KdTree::size() const { return impl_->adaptor.points.rows(); }

Eigen::Index KdTree::nearest(const Eigen::Vector3d& q, double max_distance_sq, double* distance_sq) const {
  if (size() == 0) return -1;
  BoundedNearest result(max_distance_sq);
  impl_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
  if (!result.full()) return -1;
  if (distance_sq) *distance_sq = result.worst;
  return static_cast<Eigen::Index>(result.index);
}

Eigen::Index KdTree::nearest_two(const Eigen::Vector3d& q, double max_distance_sq, double* first_sq,
                                 double* second_sq) const {
  BoundedTwoNearest result(max_distance_sq);
  if (size() > 0) impl_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
  *first_sq = result.first;
  *second_sq = result.second;
  return result.full() ? static_cast<Eigen::Index>(result.index) : -1;
}

void KdTree::knn(const Eigen::Vector3d& q, int k, std::vector<Eigen::Index>& indices,
                 std::vector<double>& distances_sq) const {
  const size_t n = std::min<size_t>(static_cast<size_t>(std::max(k, 0)), static_cast<size_t>(size()));
  std::vector<size_t> idx(n);
  distances_sq.resize(n);
  size_t found = 0;
  if (n > 0) {
    nanoflann::KNNResultSet<double, size_t> result(n);
    result.init(idx.data(), distances_sq.data());
    impl_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
    found = result.size();
  }
  indices.resize(found);
  distances_sq.resize(found);
  for (size_t i = 0; i < found; ++i) indices[i] = static_cast<Eigen::Index>(idx[i]);
}

}  // namespace posemotion::icp
