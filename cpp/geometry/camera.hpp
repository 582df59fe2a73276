#pragma once
// Pinhole camera in the OpenCV convention (camera x right, y down, z forward along the
// optical axis), shared by every component that meets a 3x3 intrinsic matrix
//   K = [fx s cx; 0 fy cy; 0 0 1].
// A camera-frame point (x, y, z), z > 0, projects to
//   u = fx x/z + s y/z + cx,  v = fy y/z + cy,
// and back-projection inverts this for a known depth z (metres).
#include <Eigen/Core>
#include <string>

namespace posemotion::geometry {

// N x 3 points (metres) and N x 2 pixels (u, v), row-major so that they map one-to-one
// onto NumPy (N, 3) / (N, 2) float64 arrays.
using Points3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Pixels2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

// Throws std::invalid_argument("<name>: ...") unless every entry is finite, the focal
// lengths fx = K(0,0) and fy = K(1,1) are positive, and the lower triangle and last row
// are [0 .; 0 0 1] (K(2,2) to 1e-12). The messages say "focal lengths" for the fx, fy case.
void validate_intrinsics(const Eigen::Matrix3d& K, const std::string& name = "K");

// Pixels (u, v) of object-frame points seen from T_cam_obj (4x4, x_cam = R x_obj + t).
// Points at or behind the camera plane (camera z <= 0) or with a non-finite camera z get
// NaN in both u and v (no projection exists; NaN rather than inf so that no comparison
// with an image size can accept them). K is validated; T_cam_obj is used as given.
Pixels2 project(const Points3& points, const Eigen::Matrix4d& T_cam_obj, const Eigen::Matrix3d& K);

// Camera-frame points of pixels (u, v) at depths z (metres, along the optical axis, one
// per pixel): y = (v - cy) z / fy, x = (u - cx - s (v - cy) / fy) z / fx. Any z is
// accepted (the formula is linear in z; NaN propagates). Throws std::invalid_argument
// when z.size() != pixels.rows() or K is invalid.
Points3 backproject(const Pixels2& pixels, const Eigen::VectorXd& z, const Eigen::Matrix3d& K);

// Angle in [0, pi] (radians) of the relative rotation Ra^T Rb, computed as
// atan2(|vee(M - M^T)/2|, (trace M - 1)/2) with M = Ra^T Rb: sin and cos of the angle
// both enter, so it stays accurate near 0 (where acos((tr - 1)/2) loses half the
// digits) and near pi (where the vee norm alone does).
double rotation_angle(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb);

}  // namespace posemotion::geometry
