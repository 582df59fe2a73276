#include "icp/nearest.hpp"

#include <cmath>
#include <limits>

#include "icp/kdtree.hpp"
#include "icp/threads.hpp"

namespace posemotion::icp {

Eigen::VectorXd nearest_distances(const Points& query, const Points& points, int num_threads) {
  require_finite(query, "query");
  require_finite(points, "points");
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd out = Eigen::VectorXd::Constant(query.rows(), kInf);
  if (points.rows() == 0) return out;
  const KdTree tree(points);
  const Eigen::Index n = query.rows();
  const int threads = resolve_threads(num_threads);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    double d2 = kInf;
    tree.nearest(query.row(i).transpose(), kInf, &d2);
    out(i) = std::sqrt(d2);
  }
  return out;
}

}  // namespace posemotion::icp
