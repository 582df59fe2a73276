#pragma once
// Per-point covariances for generalized ICP (Segal, Haehnel, Thrun, "Generalized-ICP",
// RSS 2009, section III.B: the "plane-to-plane" model).
//
// Each point's covariance comes from its k nearest neighbours (the point itself
// included) and is then regularised to a plane: the eigenvalues of the sample
// covariance are replaced by (epsilon, 1, 1) (smallest first), keeping its
// eigenvectors. Why not the sample covariance itself: on sparse or unevenly sampled
// scans its eigenvalues describe the sampling pattern, not the surface (two scans of
// the same wall disagree), and it can be singular. The plane form says only "this
// point lies on a surface with this normal": it is scale free (independent of the
// point spacing), the same on both scans, and C_t + R C_s R^T always has eigenvalues
// >= 2 epsilon, so it can be inverted. Segal et al. and small_gicp use epsilon = 1e-3.
// Where the neighbours do not span a plane (second eigenvalue <= 1e-6 of the largest:
// coincident or collinear points) no normal exists and the identity is used instead
// (a point-to-point term for that point).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "icp/point_types.hpp"

namespace posemotion::icp {

using Covariances = std::vector<Eigen::Matrix3d>;

// Plane-regularised covariance of each point from its k (>= 3) nearest neighbours;
// epsilon in (0, 1]. Throws std::invalid_argument for bad k, epsilon or points.
Covariances estimate_covariances_knn(const Points& points, int k, double epsilon = 1e-3, int num_threads = 0);
// The same with a KD-tree already built over `points` (ICP reuses the target's).
class KdTree;
Covariances estimate_covariances_knn(const Points& points, const KdTree& tree, int k, double epsilon, int num_threads);

// U diag(epsilon, 1, 1) U^T for the eigenvectors U of the symmetric matrix C (the
// identity when C has no plane, see above).
Eigen::Matrix3d regularize_plane(const Eigen::Matrix3d& C, double epsilon);

// Throws std::invalid_argument("<name>: ...") unless there is one finite, symmetric,
// positive definite 3x3 matrix per point.
void require_covariances(const Covariances& covariances, Eigen::Index num_points, const std::string& name);

}  // namespace posemotion::icp
