#pragma once
// One point-to-point motion of the set-point H(t) (report chapter 4): a path
// (screw_path.hpp) timed by a soft motion profile (soft_motion_profile.hpp) whose limits
// come from profile_limits.hpp.
//
// Sampling convention: the twist is [angular velocity; linear velocity of the set-point
// origin], both in the world frame (the report's v = r x w + lambda w, eq. 4.33 / 4.76),
// NOT the spatial twist's velocity of the point at the world origin. acceleration() and
// jerk() are the time derivatives of these two world-frame vectors.
//
// Time is measured from the motion's start. Times outside [0, duration] are clamped: the
// pose is held at the start or the goal and velocity, acceleration and jerk are zero
// there (a controller may run past the end); a motion planned from a moving state gives its
// start state (moving) for t <= 0. A NaN time throws std::invalid_argument.
//
// From a moving state (from_state, stop_at, replan) the motion stays on one screw path
// through the current pose and runs the 1-DoF profile of jerk_profile.hpp on its coordinate:
// pose, twist and acceleration are continuous with the given state, and the profile bounds
// (V, A, J) are a feasible choice of profile_limits.hpp for that path, so every limit that
// holds for rest-to-rest motions on the path holds here too.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()

#include "geometry/se3.hpp"
#include "motion/jerk_profile.hpp"
#include "motion/motion_limits.hpp"
#include "motion/profile_limits.hpp"
#include "motion/screw_path.hpp"
#include "motion/soft_motion_profile.hpp"

namespace posemotion::motion {

struct SetPoint {
  Eigen::Matrix4d pose;
  geometry::Vector6d twist, acceleration, jerk;  // [angular; linear of the set-point origin]
};

class Motion {
 public:
  // Validates both poses (geometry::validate_rigid, names "H_start"/"H_end") and the
  // limits; throws std::invalid_argument naming the problem.
  Motion(const Eigen::Matrix4d& H_start, const Eigen::Matrix4d& H_end, const MotionLimits& limits);

  // Plans from H_now moving with twist and acceleration (the sampling convention above) to
  // H_goal at rest. The state must move along the screw path from H_now to H_goal (the
  // current path continued to a new end, ahead or behind); when H_goal equals H_now the
  // path is the screw of the twist. Zero twist and acceleration give the rest-to-rest motion.
  // Throws std::invalid_argument naming "twist" or "acceleration" when the state leaves that
  // path (relative residual above 1e-9), and as the constructor for bad poses and limits.
  static Motion from_state(const Eigen::Matrix4d& H_now, const Eigen::Matrix4d& H_goal, const MotionLimits& limits,
                           const geometry::Vector6d& twist, const geometry::Vector6d& acceleration);

  // The shortest jerk-limited stop from the state at time t (clamped to [0, duration]) on
  // this path under this motion's profile bounds; its time 0 is this motion's time t.
  Motion stop_at(double t) const;
  // Re-plan from the state at time t to H_goal under this motion's limits: on this path when
  // H_goal lies on it (within 1e-9 m and rad), otherwise as from_state.
  Motion replan(double t, const Eigen::Matrix4d& H_goal) const;

  bool starts_at_rest() const { return !moving_; }
  const MotionLimits& limits() const { return limits_; }
  // Path of the limited point (limits.point): the same screw with that point's radius.
  const PathGeometry& limited_path() const { return limited_path_; }
  // 1-DoF state on the path coordinate at time t (m for linear, rad otherwise).
  ProfileState coordinate_state(double t) const;
  // The coordinate profile of a motion from a moving state (empty for rest-to-rest ones).
  const JerkProfile& jerk_profile() const { return jerk_profile_; }

  MotionKind kind() const { return path_.kind; }
  double duration() const { return moving_ ? jerk_profile_.duration() : profile_.duration(); }
  const PathGeometry& path() const { return path_; }
  const ScrewParameters& screw() const { return path_.screw; }
  const SoftMotionProfile& profile() const { return profile_; }
  const ProfileLimits& profile_limits() const { return profile_limits_; }
  const Eigen::Matrix4d& start_pose() const { return H_B_; }
  const Eigen::Matrix4d& end_pose() const { return H_E_; }
  // Pose at coordinate 0 of the path (the start pose of a rest-to-rest motion).
  const Eigen::Matrix4d& path_origin() const { return H_path_; }

  SetPoint sample(double t) const;
  Eigen::Matrix4d pose(double t) const;
  // Pose on the path at profile coordinate q (m for linear, rad otherwise), unclamped.
  Eigen::Matrix4d pose_at_coordinate(double q) const;

 private:
  Motion() = default;
  static Motion from_state(const Eigen::Matrix4d& H_now, const Eigen::Matrix4d& H_goal, const MotionLimits& limits,
                           const geometry::Vector6d& twist, const geometry::Vector6d& acceleration,
                           const ProfileLimits* hint);
  void fill(const ProfileState& s, SetPoint* out, bool derivatives) const;
  void precompute();
  // Coordinate of pose H on this path (within 1e-9 m and rad), the turn nearest q_near for a
  // rotation; false when H is not on it.
  bool coordinate_of(const Eigen::Matrix4d& H, double q_near, double* q) const;
  // A motion on this motion's path from coordinate state (q, v, a) under bounds b: to rest at
  // target, or the shortest stop when stop is true.
  Motion on_path(double q, double v, double a, const ProfileLimits& pl, bool stop, double target) const;

  Eigen::Matrix4d H_B_, H_E_, H_path_;
  MotionLimits limits_;
  PathGeometry path_, limited_path_;
  ProfileLimits profile_limits_;
  SoftMotionProfile profile_;
  bool moving_ = false;
  JerkProfile jerk_profile_;
  // Precomputed for evaluation: K R_B and K^2 R_B with K = skew(n).
  Eigen::Matrix3d KR_, K2R_;
};

}  // namespace posemotion::motion
