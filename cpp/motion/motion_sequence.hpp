#pragma once
// Chained motions through a list of poses (report appendix A). Motion n goes from
// poses[n] to poses[n+1] under its own limits; it starts at (eq. 5.6)
//   t_s[0] = start_time,  t_s[n] = t_s[n-1] + T_f[n-1] + T_r[n-1],
// with T_r the rest period after motion n-1. During a rest the set-point is held at the
// end of the previous motion (velocity, acceleration, jerk zero); each motion starts
// exactly where the previous one ended (both use the same validated pose), so H(t) is
// continuous. Times before start_time or after the end are clamped (pose held).
#include <Eigen/Core>
#include <vector>

#include "motion/motion.hpp"

namespace posemotion::motion {

class MotionSequence {
 public:
  // poses: at least 2. limits: 1 (for every motion) or poses.size() - 1. rests: 1 (the
  // same rest after every motion but the last) or poses.size() - 2 values, each >= 0
  // (an empty list when there is a single motion is accepted too).
  MotionSequence(const std::vector<Eigen::Matrix4d>& poses, const std::vector<MotionLimits>& limits,
                 const std::vector<double>& rests, double start_time);

  const std::vector<Motion>& motions() const { return motions_; }
  const std::vector<double>& start_times() const { return start_times_; }
  double start_time() const { return start_times_.front(); }
  double end_time() const { return start_times_.back() + motions_.back().duration(); }
  double duration() const { return end_time() - start_time(); }

  SetPoint sample(double t) const;
  Eigen::Matrix4d pose(double t) const;

 private:
  // Index of the motion whose interval [t_s[n], t_s[n+1]) contains t (clamped).
  std::size_t index_at(double t) const;

  std::vector<Motion> motions_;
  std::vector<double> start_times_;
};

}  // namespace posemotion::motion
