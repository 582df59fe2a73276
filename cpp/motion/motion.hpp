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
// there (a controller may run past the end). A NaN time throws std::invalid_argument.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()

#include "geometry/se3.hpp"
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

  MotionKind kind() const { return path_.kind; }
  double duration() const { return profile_.duration(); }
  const PathGeometry& path() const { return path_; }
  const ScrewParameters& screw() const { return path_.screw; }
  const SoftMotionProfile& profile() const { return profile_; }
  const ProfileLimits& profile_limits() const { return profile_limits_; }
  const Eigen::Matrix4d& start_pose() const { return H_B_; }
  const Eigen::Matrix4d& end_pose() const { return H_E_; }

  SetPoint sample(double t) const;
  Eigen::Matrix4d pose(double t) const;
  // Pose on the path at profile coordinate q (m for linear, rad otherwise), unclamped.
  Eigen::Matrix4d pose_at_coordinate(double q) const;

 private:
  void fill(const ProfileState& s, SetPoint* out, bool derivatives) const;

  Eigen::Matrix4d H_B_, H_E_;
  PathGeometry path_;
  ProfileLimits profile_limits_;
  SoftMotionProfile profile_;
  // Precomputed for evaluation: K R_B and K^2 R_B with K = skew(n).
  Eigen::Matrix3d KR_, K2R_;
};

}  // namespace posemotion::motion
