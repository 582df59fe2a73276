#include "motion/screw_path.hpp"

#include <cmath>

#include "geometry/rigid.hpp"

namespace posemotion::motion {

const char* to_string(MotionKind kind) {
  switch (kind) {
    case MotionKind::None: return "none";
    case MotionKind::Linear: return "linear";
    case MotionKind::Rotation: return "rotation";
    case MotionKind::Screw: return "screw";
  }
  return "unknown";
}

Eigen::Vector3d ScrewParameters::r_at(double phi) const { return std::cos(phi) * r + std::sin(phi) * r90; }

PathGeometry classify_path(const Eigen::Matrix4d& H_B, const Eigen::Matrix4d& H_E) {
  PathGeometry g;
  const Eigen::Vector3d p_B = H_B.topRightCorner<3, 1>();
  const Eigen::Vector3d d = H_E.topRightCorner<3, 1>() - p_B;  // eq. 4.19
  const Eigen::Matrix3d R_rel = H_E.topLeftCorner<3, 3>() * H_B.topLeftCorner<3, 3>().transpose();
  const geometry::AxisAngle aa = geometry::so3_axis_angle(R_rel);
  const double dist = d.norm();
  const bool rotates = aa.angle > kAngleTolerance;
  const bool moves = dist > kPositionTolerance;
  if (!rotates) {
    g.kind = moves ? MotionKind::Linear : MotionKind::None;
    g.length = moves ? dist : 0.0;
    if (moves) g.direction = d / dist;
    g.twist.tail<3>() = moves ? d : Eigen::Vector3d::Zero();
    return g;
  }
  ScrewParameters& s = g.screw;
  s.axis = aa.axis;
  s.angle = aa.angle;
  if (!moves) {
    // Pure rotation about an axis through the set-point origin: r = 0, lambda = 0.
    g.kind = MotionKind::Rotation;
    s.axis_point = p_B;
    g.twist.head<3>() = aa.angle * aa.axis;
    g.twist.tail<3>() = -g.twist.head<3>().cross(p_B);
    return g;
  }
  g.kind = MotionKind::Screw;
  Eigen::Matrix4d H_rel = Eigen::Matrix4d::Identity();
  H_rel.topLeftCorner<3, 3>() = R_rel;
  H_rel.topRightCorner<3, 1>() = H_E.topRightCorner<3, 1>() - R_rel * p_B;  // H_E H_B^-1
  g.twist = geometry::se3_log(H_rel);
  const Eigen::Vector3d v = g.twist.tail<3>();
  // Twist of a screw: v = -w x q + lambda w (q on the axis), so lambda = n.v / theta and
  // the axis point nearest the world origin is q = n x v / theta.
  s.pitch = s.axis.dot(v) / s.angle;
  const Eigen::Vector3d q = s.axis.cross(v) / s.angle;
  const Eigen::Vector3d to_axis = q - p_B;
  s.r = to_axis - to_axis.dot(s.axis) * s.axis;
  s.r90 = s.axis.cross(s.r);
  s.axis_point = p_B + s.r;
  return g;
}

ScrewParameters report_screw_parameters(const Eigen::Vector3d& p_B, const Eigen::Vector3d& p_E,
                                        const Eigen::Vector3d& axis, double angle) {
  ScrewParameters s;
  s.axis = axis;
  s.angle = angle;
  const Eigen::Vector3d d = p_E - p_B;             // 4.19
  const Eigen::Vector3d d_t = d.dot(axis) * axis;  // 4.20 (as a vector)
  s.pitch = d.dot(axis) / angle;                   // 4.23, signed
  const Eigen::Vector3d d_r = d - d_t;             // 4.22
  const Eigen::Vector3d c = axis.cross(d_r);
  if (c.norm() > 0.0) {
    const Eigen::Vector3d d_c_hat = c / c.norm();         // 4.24
    const double phi = 0.5 * angle;                       // 4.25
    const double d_c = 0.5 * d_r.norm() / std::tan(phi);  // 4.26-4.28
    s.r = d_c * d_c_hat + 0.5 * d_r;                      // 4.29-4.30
  }
  s.r90 = axis.cross(s.r);  // 4.31
  s.axis_point = p_B + s.r;
  return s;
}

}  // namespace posemotion::motion
