#pragma once
// Limits of a motion (report eq. 4.69-4.86). Each of the six limits is either a bound on
// the norm of the world-frame vector (a scalar) or a bound on each world axis component
// (a 3-vector). Linear limits apply to one point fixed to the moving frame, `point`, given
// in that frame (metres; the set-point origin by default, e.g. the tip of a tool or the
// centre of a grasped cup otherwise); angular limits to the frame's angular velocity,
// acceleration and jerk. Units: m/s, m/s^2, m/s^3, rad/s, rad/s^2, rad/s^3.
#include <Eigen/Core>
#include <string>

namespace posemotion::motion {

struct Limit {
  Eigen::Vector3d value = Eigen::Vector3d::Constant(1.0);
  bool per_axis = false;  // false: value.x() bounds the norm

  static Limit norm(double bound) { return {Eigen::Vector3d::Constant(bound), false}; }
  static Limit axes(const Eigen::Vector3d& bounds) { return {bounds, true}; }

  // Largest k such that k * u satisfies the limit, u a unit vector (eq. 4.70-4.74
  // corrected: alpha = min_i limit_i / |u_i| over the components with u_i != 0).
  double along(const Eigen::Vector3d& u) const;
  // Is vector x within the limit, with relative slack rel?
  bool admits(const Eigen::Vector3d& x, double rel) const;
};

struct MotionLimits {
  Limit linear_velocity, linear_acceleration, linear_jerk;
  Limit angular_velocity, angular_acceleration, angular_jerk;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // limited point in the moving frame (m)

  // Throws std::invalid_argument("<name>: ...") when a value is not finite and > 0, or the
  // point is not finite.
  void validate() const;
};

}  // namespace posemotion::motion
