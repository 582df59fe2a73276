#pragma once
// Validation of rigid transforms at the library's boundary.
//
// Every pose that enters posemotion (a 4x4 homogeneous matrix H = [R p; 0 0 0 1],
// metres) passes through validate_rigid(). A rotation block that is orthonormal
// only to within kOrthonormalTolerance is projected onto SO(3) (nearest rotation
// in the Frobenius norm, by SVD); anything worse, a reflection, a non-finite entry
// or a last row other than [0 0 0 1] is rejected with std::invalid_argument
// (pybind11 turns it into ValueError) whose message names the problem.
#include <Eigen/Core>
#include <Eigen/LU>
#include <string>

namespace posemotion::geometry {

// Largest accepted |R^T R - I| entry. The report's own H1 (section 4.4.1) is
// printed to 4 digits and is orthonormal only to about 4e-5, so printed poses
// must pass; a matrix 1e-3 away from orthonormal is a bug, not rounding.
inline constexpr double kOrthonormalTolerance = 1e-3;
// Below this |R^T R - I| a rotation counts as orthonormal to rounding and is not projected.
inline constexpr double kProjectionThreshold = 4e-16;
// Largest accepted deviation of the last row from [0 0 0 1].
inline constexpr double kLastRowTolerance = 1e-9;

// 3x3 skew-symmetric matrix of w, so that skew(w) * x == w.cross(x).
Eigen::Matrix3d skew(const Eigen::Vector3d& w);
// Inverse of skew() on the skew-symmetric part: vee(S) = (S32, S13, S21) of (S - S^T)/2.
Eigen::Vector3d vee(const Eigen::Matrix3d& S);

// Nearest rotation matrix to M (Frobenius norm), det = +1.
Eigen::Matrix3d project_to_so3(const Eigen::Matrix3d& M);

// Returns H with its rotation block projected onto SO(3); throws
// std::invalid_argument("<name>: ...") when H is not a rigid transform.
Eigen::Matrix4d validate_rigid(const Eigen::Matrix4d& H, const std::string& name = "H");

// Inverse of a rigid transform: [R^T, -R^T p; 0 1].
Eigen::Matrix4d rigid_inverse(const Eigen::Matrix4d& H);

}  // namespace posemotion::geometry
