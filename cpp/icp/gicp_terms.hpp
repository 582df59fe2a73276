#pragma once
// One correspondence of generalized ICP (Segal, Haehnel, Thrun, RSS 2009, eq. 2):
// for a source point moved to p = T p_s, its target match q, and their covariances,
//   e = p - q,   M = (C_t + R C_s R^T)^-1,   cost = e^T M e,
// the Mahalanobis distance of e under the combined covariance. Gauss-Newton, as in the
// paper (and small_gicp), holds M at its value at the current R within one iteration:
// only e is linearised. The update is a left twist xi = (w, v) about a pivot c,
// p(xi) = exp(w) (p - c) + c + v + O(|xi|^2), so de/dxi = J = [ -[p - c]x , I ].
//
// Scale of the residual: the information is multiplied by 2 epsilon (epsilon of the
// plane regularisation, covariance.hpp). For two coinciding planes, C_t + R C_s R^T =
// U diag(2 epsilon, 2, 2) U^T, so r^2 = 2 epsilon e^T M e = (n.e)^2 + epsilon |e_tangent|^2:
// r is the point-to-plane distance in metres (plus a small tangential term), and the
// robust kernels take the same kernel_scale (m) as for the other objectives. A constant
// scale does not change the least-squares minimiser.
#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "geometry/rigid.hpp"

namespace posemotion::icp {

struct GicpTerm {
  Eigen::Vector3d e;              // p - q (m)
  Eigen::Matrix3d M;              // scaled information 2 epsilon (C_t + R C_s R^T)^-1
  Eigen::Matrix<double, 3, 6> J;  // de/d(w, v) for a left twist about the pivot
  double r = 0.0;                 // sqrt(e^T M e), metres (see above)
};

// p: transformed source point; q: its target match; C_source_rotated = R C_s R^T.
inline GicpTerm gicp_term(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Matrix3d& C_target,
                          const Eigen::Matrix3d& C_source_rotated, const Eigen::Vector3d& pivot, double info_scale) {
  GicpTerm t;
  t.e = p - q;
  t.M = info_scale * (C_target + C_source_rotated).inverse();  // closed-form 3x3 inverse
  t.J.leftCols<3>() = -geometry::skew(p - pivot);
  t.J.rightCols<3>().setIdentity();
  t.r = std::sqrt(std::max(0.0, t.e.dot(t.M * t.e)));
  return t;
}

// Adds the weighted Gauss-Newton terms w J^T M J and w J^T M e. With J = [S, I],
// S = -[p - c]x, the blocks are S^T M S, S^T M, M and S^T M e, M e: written out, this is
// about a third of the flops of the generic 6x3 products (the test checks it against them).
inline void gicp_accumulate(const GicpTerm& t, double w, Eigen::Matrix<double, 6, 6>& H,
                            Eigen::Matrix<double, 6, 1>& g) {
  const Eigen::Matrix3d S = t.J.leftCols<3>();
  const Eigen::Matrix3d wM = w * t.M;
  const Eigen::Matrix3d wMS = wM * S;
  const Eigen::Vector3d wMe = wM * t.e;
  H.topLeftCorner<3, 3>().noalias() += S.transpose() * wMS;
  H.topRightCorner<3, 3>() += wMS.transpose();  // (S^T M)
  H.bottomLeftCorner<3, 3>() += wMS;            // (M S)
  H.bottomRightCorner<3, 3>() += wM;
  g.head<3>().noalias() += S.transpose() * wMe;
  g.tail<3>() += wMe;
}

}  // namespace posemotion::icp
