#include "icp/covariance.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

#include "icp/kdtree.hpp"
#include "icp/point_ops.hpp"

namespace posemotion::icp {

Eigen::Matrix3d regularize_plane(const Eigen::Matrix3d& C, double epsilon) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  const Eigen::Vector3d lambda = es.eigenvalues();  // ascending
  if (es.info() != Eigen::Success || !lambda.allFinite() || !(lambda(1) > 1e-6 * lambda(2)))
    return Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d U = es.eigenvectors();
  return U * Eigen::Vector3d(epsilon, 1.0, 1.0).asDiagonal() * U.transpose();
}

Covariances estimate_covariances_knn(const Points& points, int k, double epsilon, int num_threads) {
  require_finite(points, "points");
  if (points.rows() < 3)
    throw std::invalid_argument("points: need at least 3 points to estimate covariances, got " +
                                std::to_string(points.rows()));
  const KdTree tree(points);
  return estimate_covariances_knn(points, tree, k, epsilon, num_threads);
}

Covariances estimate_covariances_knn(const Points& points, const KdTree& tree, int k, double epsilon, int num_threads) {
  if (k < 3)
    throw std::invalid_argument("covariance_neighbours: need at least 3 neighbours for a plane, got " +
                                std::to_string(k));
  if (!(epsilon > 0.0 && epsilon <= 1.0)) throw std::invalid_argument("covariance_epsilon: must be in (0, 1]");
  if (points.rows() < 3)
    throw std::invalid_argument("points: need at least 3 points to estimate covariances, got " +
                                std::to_string(points.rows()));
  if (tree.size() != points.rows()) throw std::invalid_argument("tree: not built over these points");
  Covariances out(static_cast<size_t>(points.rows()));
  for_each_neighbourhood_scatter(points, tree, k, num_threads, [&](Eigen::Index i, const Eigen::Matrix3d& C) {
    out[static_cast<size_t>(i)] = regularize_plane(C, epsilon);
  });
  return out;
}

void require_covariances(const Covariances& covariances, Eigen::Index num_points, const std::string& name) {
  if (static_cast<Eigen::Index>(covariances.size()) != num_points)
    throw std::invalid_argument(name + ": expected " + std::to_string(num_points) +
                                " 3x3 covariances (one per point), got " + std::to_string(covariances.size()));
  for (size_t i = 0; i < covariances.size(); ++i) {
    const Eigen::Matrix3d& C = covariances[i];
    const std::string which = name + ": covariance " + std::to_string(i);
    if (!C.allFinite()) throw std::invalid_argument(which + " is not finite");
    const double scale = C.cwiseAbs().maxCoeff();
    if ((C - C.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
      throw std::invalid_argument(which + " is not symmetric");
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(C);
    if (!(es.eigenvalues()(0) > 0.0))
      throw std::invalid_argument(which + " is not positive definite (smallest eigenvalue " +
                                  std::to_string(es.eigenvalues()(0)) + ")");
  }
}

}  // namespace posemotion::icp
