#pragma once
// SO(3)/SE(3) exponential and logarithm (report eq. 2.x and 4.1-4.13; closed forms as in
// ../shared/REFERENCES.md section 2), robust for every rotation angle in [0, pi].
//
// Twists are xi = [w; v] (angular part first), in the frame in which H is expressed:
// exp(xi) = [R, V v; 0 1] with R = exp(skew(w)), V the left Jacobian of SO(3).
// Angles are extracted with atan2 (never acos), small angles use series, and near pi
// the axis comes from the symmetric part of R.
//
// Deterministic choice exactly at pi (and whenever sin(theta) underflows to an exact
// zero skew part): the axis n is taken from the column k of (R + R^T)/2 + I with the
// largest diagonal entry and its sign is chosen so that n_k > 0. Away from pi the sign
// follows the skew part of R, so log is continuous on theta in [0, pi).
#include <Eigen/Core>

namespace posemotion::geometry {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// Axis-angle form of a rotation: unit axis and angle in [0, pi]. For theta == 0 the
// axis is (1, 0, 0) by convention (any axis is correct).
struct AxisAngle {
  Eigen::Vector3d axis;
  double angle;
};

// Rodrigues: exp(skew(theta * axis)) for a unit axis (eq. 4.5).
Eigen::Matrix3d rodrigues(const Eigen::Vector3d& unit_axis, double angle);
// exp of a rotation vector w (|w| = angle); any magnitude, series near 0.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w);
// Axis and angle in [0, pi] of a rotation matrix (assumed in SO(3)).
AxisAngle so3_axis_angle(const Eigen::Matrix3d& R);
// Rotation vector theta * axis of R, theta in [0, pi].
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);

// exp of a twist xi = [w; v] -> 4x4 rigid transform.
Eigen::Matrix4d se3_exp(const Vector6d& xi);
// log of a rigid transform (assumed valid: see validate_rigid) -> [w; v], |w| in [0, pi].
Vector6d se3_log(const Eigen::Matrix4d& H);

// Series-safe coefficients (exposed for tests):
// sin(t)/t, (1 - cos t)/t^2, (t - sin t)/t^3, and (1 - (t/2) cot(t/2))/t^2 (the V^-1
// coefficient, tends to 1/12).
double sinc(double t);
double one_minus_cos_over_t2(double t);
double t_minus_sin_over_t3(double t);
double left_jacobian_inverse_coefficient(double t);

}  // namespace posemotion::geometry
