#pragma once
// Limits of the 1-DoF profile of a path (report eq. 4.69-4.86, corrected and completed).
//
// Linear motion, profile on the travelled length q, p = p_B + q u: the linear limits
// along u (alpha = min_i limit_i/|u_i|, eq. 4.72-4.74 with min and abs). Pure rotation,
// profile on the angle phi about the fixed axis n: the angular limits along n. Both are
// exactly time-optimal: the path is fixed and the profile is the time-optimal one.
//
// Screw, profile on phi: the angular limits along n bound (V, A, J) directly. The
// set-point origin moves on a helix (screw_path.hpp); with e = -r(phi) (|e| = rho = |r|,
// perpendicular to n) and L = sqrt(rho^2 + lambda^2) its derivatives are
//   v = phi' (n x e + lambda n)
//   a = phi'' (n x e + lambda n) - phi'^2 e                       (centripetal term)
//   j = (phi''' - phi'^3)(n x e) - 3 phi' phi'' e + phi''' lambda n
// where n x e, e, n are orthogonal. With |phi'| <= V, |phi''| <= A, |phi'''| <= J:
//   norm:     |v| <= V L,  |a|^2 <= A^2 L^2 + V^4 rho^2,
//             |j|^2 <= rho^2 ((J + V^3)^2 + 9 V^2 A^2) + lambda^2 J^2;
//   axis i:   the in-plane part is a vector of known magnitude rotating in the plane
//             normal to n, whose i-component is at most its magnitude times
//             s_i = sqrt(1 - n_i^2) = |n x e_i|; the axial part is lambda n_i times phi', phi'', phi''':
//             |v_i| <= V (rho s_i + |lambda n_i|),
//             |a_i| <= rho s_i sqrt(A^2 + V^4) + |lambda n_i| A,
//             |j_i| <= rho s_i sqrt((J + V^3)^2 + 9 V^2 A^2) + |lambda n_i| J.
// These hold over the whole path, whatever its angle. (V, A, J) are chosen inside this
// feasible set to minimise the profile's duration: the greedy choice (largest V, then
// largest A at V, then largest J) is kept when its duration is within 1e-4 of a lower
// bound (the same problem without centripetal terms), otherwise a nested search over V and
// A (J then at its largest feasible value, so every candidate is feasible by construction)
// runs and the better choice is kept. The search (ScrewSearch::Fast) uses that a profile is
// unchanged when its bounds are lowered to the peaks it reaches, so the optimum reaches its
// V and A and both lie below the lower-bound profile's peaks, and A <= sqrt(J V) (eq. 4.68);
// on these brackets it runs Brent's method per level, tries the bracket's top first when a
// limit may bind there, and warm-starts the inner search around the best A found for a
// nearby V. The first planner's nested golden sections (12 x 12) are kept as
// ScrewSearch::NestedGolden, the reference of the property test and the benchmark
// (tests/benchmarks/bench_motion_plan.cpp). Screws are therefore safe but not exactly
// time-optimal: the bounds are worst cases over the path; duration_lower_bound bounds the
// loss.
#include "motion/motion_limits.hpp"
#include "motion/screw_path.hpp"

namespace posemotion::motion {

struct ProfileLimits {
  double velocity = 0.0, acceleration = 0.0, jerk = 0.0;
  bool searched = false;  // true when the greedy screw choice was not provably near-optimal
  // Screws: no profile within the limits is faster than this (centripetal terms dropped);
  // linear motions and rotations: 0 (their profile is exactly time-optimal).
  double duration_lower_bound = 0.0;
};

// How a screw whose greedy choice is not provably near-optimal is searched: Fast (default)
// or the first planner's NestedGolden (12 x 12 golden sections), kept as the reference that
// tests and benchmarks compare against.
enum class ScrewSearch { Fast, NestedGolden };

ProfileLimits choose_profile_limits(const PathGeometry& path, const MotionLimits& limits,
                                    ScrewSearch method = ScrewSearch::Fast);

// Profile bounds for a motion on path that starts in the moving coordinate state (v0, a0)
// and ends at rest at coordinate target (relative to the state). The rest-to-rest choice for
// the distance |target| is kept when it is feasible and the state is safe under it
// (jerk_profile.hpp: state_is_safe). Otherwise (screws only: for linear motions and
// rotations the choice is the whole feasible box) the fastest plan is kept among hint (the
// bounds the state was planned under) and feasible bounds on a grid of V >= |v0| and
// A >= |a0| (J then at its largest feasible value) under which the state is safe; when none
// exists the state itself is beyond the limits and the rest-to-rest choice is returned (the
// profile then brakes).
ProfileLimits choose_profile_limits_for_state(const PathGeometry& path, const MotionLimits& limits, double v0,
                                              double a0, double target, const ProfileLimits* hint = nullptr);

// Worst-case linear velocity/acceleration/jerk of the set-point origin on the helix for
// profile bounds (V, A, J): true when all three linear limits hold (with relative slack
// rel). Exposed for tests.
bool helix_within_limits(const ScrewParameters& screw, const MotionLimits& limits, double V, double A, double J,
                         double rel);
// Largest ratio bound / limit over the linear limits (which: 0-2 norm v/a/j, 3 + 3k + i
// per-axis quantity k on axis i).
double helix_limit_ratio(const ScrewParameters& screw, const MotionLimits& limits, double V, double A, double J,
                         int* which);

}  // namespace posemotion::motion
