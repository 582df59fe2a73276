#pragma once
// Path classification and screw parameters (report section 4.2, eq. 4.1-4.41,
// algorithms 1-2).
//
// The path from H_B to H_E is H(s) = exp(s log(H_E H_B^-1)) H_B, s in [0, 1] (world
// frame). Its explicit form, used for evaluation: with unit axis n, angle theta, signed
// pitch lambda and r the perpendicular vector from the start position to the axis,
//   R(phi) = Rot(n, phi) R_B,
//   p(phi) = p_B + (1 - cos phi) r - sin phi r90 + phi lambda n,   r90 = n x r (eq. 4.31),
// phi = s theta in [0, theta]; the vector from the set-point to the axis is
// r(phi) = cos phi r + sin phi r90 (eq. 4.32).
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()
#include <string>

#include "geometry/se3.hpp"

namespace posemotion::motion {

enum class MotionKind { None, Linear, Rotation, Screw };
const char* to_string(MotionKind kind);

// Below these, a rotation angle (rad) or a displacement (m) counts as zero: poses that
// differ by less than both are "no motion"; a screw whose angle is below kAngleTolerance
// is a linear motion (its rotation, at most 1e-12 rad, is dropped) and one whose
// displacement is below kPositionTolerance a pure rotation (displacement dropped).
inline constexpr double kAngleTolerance = 1e-12;
inline constexpr double kPositionTolerance = 1e-12;

struct ScrewParameters {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // unit w-hat, world frame
  double angle = 0.0;                               // theta in [0, pi]
  double pitch = 0.0;                               // lambda = (d . w-hat) / theta, m/rad (eq. 4.23, signed)
  Eigen::Vector3d r = Eigen::Vector3d::Zero();      // start position -> axis, perpendicular to the axis (4.24-4.30)
  Eigen::Vector3d r90 = Eigen::Vector3d::Zero();    // w-hat x r (4.31)
  Eigen::Vector3d axis_point = Eigen::Vector3d::Zero();  // p_B + r: a point on the axis

  // r(phi) = cos(phi) r + sin(phi) r90 (eq. 4.32).
  Eigen::Vector3d r_at(double phi) const;
};

struct PathGeometry {
  MotionKind kind = MotionKind::None;
  geometry::Vector6d twist = geometry::Vector6d::Zero();  // log(H_E H_B^-1) = [theta n; v]
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();   // linear motion: unit (p_E - p_B)
  double length = 0.0;                                    // linear motion: |p_E - p_B| (m)
  ScrewParameters screw;                                  // rotation / screw
};

// Classify the path between two validated poses and compute its parameters from
// se3_log (rotation and screw: axis and angle from log, pitch and r from its v part).
PathGeometry classify_path(const Eigen::Matrix4d& H_B, const Eigen::Matrix4d& H_E);

// The report's own construction of lambda, r and r90 (eq. 4.19-4.31: d, d_t, d_r,
// d_c-hat, phi = theta/2, d_c = (|d_r|/2)/tan(phi), r = d_c + d_r/2) for a given axis and
// angle; used to check classify_path against the report.
ScrewParameters report_screw_parameters(const Eigen::Vector3d& p_B, const Eigen::Vector3d& p_E,
                                        const Eigen::Vector3d& axis, double angle);

}  // namespace posemotion::motion
