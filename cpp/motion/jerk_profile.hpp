#pragma once
// 1-DoF jerk-limited profiles from an arbitrary state (p0, v0, a0): the time-optimal motion
// to a target at rest and the shortest stop, under |v| <= V, |a| <= A, |j| <= J.
//
// A profile is a list of segments of constant jerk. The planner to a target at rest
// builds it from three parts (the derivation is in jerk_profile.cpp):
//   brake   jerk -sign(a0) J while |a0| > A, until |a| = A (only when the state starts
//           outside the acceleration limit);
//   reach   the time-optimal velocity change from (v, a) to (v_p, 0): jerk s J up to a
//           peak acceleration, a plateau at s A if that peak is reached, jerk -s J back to 0,
//           with s = sign(v_p - v_stop) and v_stop = v + a |a| / (2 J) the velocity at which
//           the acceleration can be brought to zero soonest;
//   cruise  at v_p for t_c >= 0, only when |v_p| = V;
//   stop    the time-optimal velocity change from (v_p, 0) to (0, 0).
// The peak velocity v_p in [-V, V] is the free parameter: every v_p whose distance equals the
// target distance (and the two cruises at +-V, where they fit) is a candidate. A second
// family has no such peak: the acceleration is moved towards zero for t_1 < |a0|/J without
// reaching it, then the shortest stop follows (the acceleration keeps its sign throughout);
// it covers distances between the shortest stop's and the v_p = v_stop member's. Every t_1
// whose distance fits is a candidate too, and the fastest of all is kept. Both families
// are bang-bang in jerk with plateaus only on a bound (|a| = A, or |v| = V with a = 0), the
// structure the maximum principle gives for a time-optimal triple integrator; the
// candidates match Ruckig's time-optimal solutions to 1e-9 (tests/python/motion/
// test_jerk_profile_ruckig.py). When the state is safe (|v0| <= V, |a0| <= A, |v_stop| <= V) the limits hold
// throughout; from an unsafe state the first part brings it back as fast as the jerk allows,
// and V is exceeded only while the state itself forces it.
#include <array>
#include <limits>
#include <vector>

#include "motion/soft_motion_profile.hpp"  // ProfileState

namespace posemotion::motion {

struct JerkSegment {
  double duration, jerk;
  // The acceleration the segment is meant to end at (NaN: whatever it integrates to). The
  // integrated one is replaced by it, so that rounding in a switch time (J dt, about 1e-16 A)
  // does not leave a residual acceleration that a long cruise would integrate.
  double end_acceleration = std::numeric_limits<double>::quiet_NaN();
};

struct ProfileBounds {
  double velocity, acceleration, jerk;  // V, A, J > 0
};

// Is (v, a) safe under the bounds: within them, and the acceleration can be brought to zero
// without |v| exceeding V? rel: relative slack.
bool state_is_safe(double v, double a, const ProfileBounds& b, double rel);

class JerkProfile {
 public:
  JerkProfile() = default;  // at rest at 0, duration 0
  // Throws std::invalid_argument naming the argument when a state value is not finite or a
  // segment has a negative or non-finite duration or jerk.
  JerkProfile(const ProfileState& start, std::vector<JerkSegment> segments);
  // A profile that ends at rest at rest_position: the integrated end state's rounding (about
  // 1e-15 relative) is replaced by exactly (rest_position, 0, 0).
  JerkProfile(const ProfileState& start, std::vector<JerkSegment> segments, double rest_position);

  double duration() const { return duration_; }
  const ProfileState& start() const { return start_; }
  const ProfileState& end() const { return end_; }
  const std::vector<JerkSegment>& segments() const { return segments_; }
  // Segment boundaries t_0 = 0, ..., t_n = duration.
  const std::vector<double>& switch_times() const { return times_; }

  // State at time t (from the start). t <= 0 gives the start state; t >= duration the end
  // state with zero jerk (a profile to rest holds its target there). NaN throws.
  ProfileState evaluate(double t) const;

 private:
  ProfileState start_{0, 0, 0, 0}, end_{0, 0, 0, 0};
  std::vector<JerkSegment> segments_;
  std::vector<double> times_{0.0};
  std::vector<ProfileState> states_;  // state at the start of each segment
  double duration_ = 0.0;
};

// Time-optimal profile from (p0, v0, a0) to (target, 0, 0). The end state is exactly the
// target (the last segment's rounding is absorbed by the end state). tolerance: the
// uncertainty of target itself (e.g. the rounding of the poses it was computed from); a
// profile ending within it (plus 1e-13 of the distances involved) counts as reaching the
// target. Near a state from which the target is reached by bringing the acceleration to
// zero at once, the time-optimal duration grows with the square root of the extra distance
// (1e-16 m more costs about 1e-8 s), so this keeps rounding from adding time. Throws
// std::invalid_argument naming the argument for non-finite input or non-positive bounds.
JerkProfile plan_to_rest(double p0, double v0, double a0, double target, const ProfileBounds& bounds,
                         double tolerance = 0.0);

// Shortest jerk-limited stop from (p0, v0, a0): the time-optimal velocity change to (0, 0),
// wherever it ends.
JerkProfile plan_stop(double p0, double v0, double a0, const ProfileBounds& bounds);

}  // namespace posemotion::motion
