#include "geometry/rigid.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace posemotion::geometry {

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  // One matrix row per line:
  // clang-format off
  S << 0.0, -w.z(), w.y(),
       w.z(), 0.0, -w.x(),
       -w.y(), w.x(), 0.0;
  // clang-format on
  return S;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& S) {
  return 0.5 * Eigen::Vector3d(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
}

Eigen::Matrix3d project_to_so3(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  // Flip the weakest singular direction if U V^T would be a reflection.
  if ((U * V.transpose()).determinant() < 0.0) U.col(2) = -U.col(2);
  return U * V.transpose();
}

Eigen::Matrix4d validate_rigid(const Eigen::Matrix4d& H, const std::string& name) {
  if (!H.allFinite()) {
    throw std::invalid_argument(name + ": pose contains NaN or infinite entries");
  }
  const Eigen::RowVector4d last_row = H.row(3);
  if ((last_row - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > kLastRowTolerance) {
    std::ostringstream msg;
    msg << name << ": last row of a homogeneous matrix must be [0 0 0 1], got [" << last_row << "]";
    throw std::invalid_argument(msg.str());
  }
  const Eigen::Matrix3d R = H.topLeftCorner<3, 3>();
  const double ortho_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho_error > kOrthonormalTolerance) {
    std::ostringstream msg;
    msg << name << ": rotation block is not orthonormal (max |R^T R - I| = " << ortho_error << " > tolerance "
        << kOrthonormalTolerance << ")";
    throw std::invalid_argument(msg.str());
  }
  if (R.determinant() < 0.0) {
    throw std::invalid_argument(name + ": rotation block is a reflection (det R < 0), not a rotation");
  }
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  // Rotations already orthonormal to rounding are kept as they are (the SVD would only
  // move them by ~1e-16 and costs more than planning a motion).
  out.topLeftCorner<3, 3>() = ortho_error > kProjectionThreshold ? project_to_so3(R) : R;
  out.topRightCorner<3, 1>() = H.topRightCorner<3, 1>();
  return out;
}

Eigen::Matrix4d rigid_inverse(const Eigen::Matrix4d& H) {
  Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d Rt = H.topLeftCorner<3, 3>().transpose();
  inv.topLeftCorner<3, 3>() = Rt;
  inv.topRightCorner<3, 1>() = -Rt * H.topRightCorner<3, 1>();
  return inv;
}

}  // namespace posemotion::geometry
