#pragma once
// The 7-segment jerk-limited rest-to-rest ("soft motion") profile of report section 4.3
// (eq. 4.50-4.68, algorithms 3-4), with the corrected closed forms:
//   A <- min(A, sqrt(J V))                          (algorithm 4, eq. 4.68)
//   T_j = A/J, D_thr1 = V^2/A + A V/J, D_thr2 = 2 A^3/J^2
//   D >= D_thr1:          T_a = V/A - A/J, T_v = (D - D_thr1)/V
//   D_thr2 <= D < D_thr1: T_a = sqrt(T_j^2/4 + D/A) - 3 T_j/2, T_v = 0
//                         (the report's algorithm 3 writes A^2/(4J) for T_j^2/4)
//   D < D_thr2:           T_a = T_v = 0, T_j = cbrt(D/(2J))
//   duration = 4 T_j + 2 T_a + T_v.
// Jerk is +J, 0, -J, 0, -J, 0, +J on the seven segments. This is the time-optimal
// rest-to-rest profile for |v| <= V, |a| <= A, |j| <= J.
//
// Evaluation is analytic. The profile is point-symmetric about (T/2, D/2):
// p(T - tau) = D - p(tau), so only the first half is integrated and the end position is
// exactly D. Times outside [0, T] are clamped: position 0 or D, derivatives 0.
#include <array>

namespace posemotion::motion {

struct ProfileState {
  double position, velocity, acceleration, jerk;
};

class SoftMotionProfile {
 public:
  // distance >= 0, limits finite and > 0; throws std::invalid_argument naming the
  // argument otherwise. distance == 0 gives duration 0.
  SoftMotionProfile(double distance, double v_max, double a_max, double j_max);
  SoftMotionProfile() = default;  // zero-length profile

  // Duration only (no evaluation tables), for planners that search over limits.
  // Arguments are assumed valid (checked by the constructor path).
  static double duration_of(double distance, double v_max, double a_max, double j_max);

  double distance() const { return distance_; }
  double t_j() const { return t_j_; }
  double t_a() const { return t_a_; }
  double t_v() const { return t_v_; }
  double duration() const { return duration_; }
  // Limits in use (a_max after the sqrt(J V) clamp) and the peaks actually reached.
  double v_limit() const { return v_max_; }
  double a_limit() const { return a_max_; }
  double j_limit() const { return j_max_; }
  double peak_velocity() const { return peak_velocity_; }
  double peak_acceleration() const { return peak_acceleration_; }
  // Segment boundaries t_0 = 0 ... t_7 = duration.
  std::array<double, 8> switch_times() const;

  ProfileState evaluate(double t) const;

 private:
  ProfileState first_half(double t) const;

  double distance_ = 0.0, v_max_ = 1.0, a_max_ = 1.0, j_max_ = 1.0;
  double t_j_ = 0.0, t_a_ = 0.0, t_v_ = 0.0, duration_ = 0.0;
  double peak_velocity_ = 0.0, peak_acceleration_ = 0.0;
  // State at the start of segments 2, 3 and 4 (t_1, t_2, t_3): position, velocity, acceleration.
  double p1_ = 0, v1_ = 0, a1_ = 0, p2_ = 0, v2_ = 0, p3_ = 0, v3_ = 0;
};

// Throws std::invalid_argument("<name>: ...") unless value is finite and > 0.
void require_positive_limit(double value, const char* name);

}  // namespace posemotion::motion
