#include "motion/soft_motion_profile.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace posemotion::motion {
namespace {

struct Durations {
  double a, t_j, t_a, t_v;
};

// Case selection of algorithm 3 (corrected), with A already clamped to sqrt(J V).
// Thresholds are compared with a relative tolerance so that a distance equal to a
// threshold up to rounding takes the branch whose formula is well conditioned there;
// the branches agree at the thresholds, so the choice changes nothing else.
Durations solve(double D, double V, double A, double J) {
  A = std::min(A, std::sqrt(J * V));  // algorithm 4, eq. 4.68
  const double t_j = A / J;
  const double d_thr1 = V * V / A + A * V / J;      // eq. 4.57
  const double d_thr2 = 2.0 * A * A * A / (J * J);  // eq. 4.59
  constexpr double kRel = 1e-12;
  if (D >= d_thr1 * (1.0 - kRel)) {
    // Cruise reached. T_a = V/A - A/J >= 0 because A <= sqrt(JV).
    const double t_a = std::max(0.0, V / A - t_j);
    return {A, t_j, t_a, std::max(0.0, (D - d_thr1) / V)};
  }
  if (D >= d_thr2 * (1.0 - kRel)) {
    // sqrt(T_j^2/4 + D/A) - 3 T_j/2, rationalised to avoid cancellation near D_thr2.
    const double x = 0.25 * t_j * t_j + D / A;
    const double t_a = std::max(0.0, (D / A - 2.0 * t_j * t_j) / (std::sqrt(x) + 1.5 * t_j));
    return {A, t_j, t_a, 0.0};
  }
  return {A, std::cbrt(D / (2.0 * J)), 0.0, 0.0};
}

}  // namespace

void require_positive_limit(double value, const char* name) {
  if (!(std::isfinite(value) && value > 0.0)) {
    std::ostringstream msg;
    msg << name << ": limit must be finite and > 0, got " << value;
    throw std::invalid_argument(msg.str());
  }
}

double SoftMotionProfile::duration_of(double D, double V, double A, double J) {
  if (D <= 0.0) return 0.0;
  const Durations d = solve(D, V, A, J);
  return 4.0 * d.t_j + 2.0 * d.t_a + d.t_v;
}

SoftMotionProfile::SoftMotionProfile(double distance, double v_max, double a_max, double j_max) {
  if (!(std::isfinite(distance) && distance >= 0.0)) {
    std::ostringstream msg;
    msg << "distance: must be finite and >= 0, got " << distance;
    throw std::invalid_argument(msg.str());
  }
  require_positive_limit(v_max, "v_max");
  require_positive_limit(a_max, "a_max");
  require_positive_limit(j_max, "j_max");
  distance_ = distance;
  v_max_ = v_max;
  j_max_ = j_max;
  a_max_ = std::min(a_max, std::sqrt(j_max * v_max));
  if (distance == 0.0) return;
  const Durations d = solve(distance, v_max, a_max, j_max);
  t_j_ = d.t_j;
  t_a_ = d.t_a;
  t_v_ = d.t_v;
  duration_ = 4.0 * t_j_ + 2.0 * t_a_ + t_v_;
  const double J = j_max;
  // Segment 1 (jerk +J) from rest.
  a1_ = J * t_j_;
  v1_ = 0.5 * J * t_j_ * t_j_;
  p1_ = J * t_j_ * t_j_ * t_j_ / 6.0;
  // Segment 2 (constant acceleration a1).
  v2_ = v1_ + a1_ * t_a_;
  p2_ = p1_ + v1_ * t_a_ + 0.5 * a1_ * t_a_ * t_a_;
  // Segment 3 (jerk -J) ends at zero acceleration.
  v3_ = v2_ + a1_ * t_j_ - 0.5 * J * t_j_ * t_j_;
  p3_ = p2_ + v2_ * t_j_ + 0.5 * a1_ * t_j_ * t_j_ - J * t_j_ * t_j_ * t_j_ / 6.0;
  peak_velocity_ = v3_;
  peak_acceleration_ = a1_;
  // Self-check of the closed forms: the first half plus cruise must cover D/2.
  const double half = p3_ + 0.5 * v3_ * t_v_;
  if (!(std::abs(2.0 * half - distance) <= 1e-9 * distance)) {
    std::ostringstream msg;
    msg << "SoftMotionProfile: internal error, profile covers " << 2.0 * half << " instead of distance " << distance;
    throw std::logic_error(msg.str());
  }
}

std::array<double, 8> SoftMotionProfile::switch_times() const {
  std::array<double, 8> t{};
  const double seg[7] = {t_j_, t_a_, t_j_, t_v_, t_j_, t_a_, t_j_};
  for (int i = 0; i < 7; ++i) t[i + 1] = t[i] + seg[i];
  t[7] = duration_;
  return t;
}

ProfileState SoftMotionProfile::first_half(double t) const {
  const double J = j_max_;
  if (t < t_j_) return {J * t * t * t / 6.0, 0.5 * J * t * t, J * t, J};
  t -= t_j_;
  if (t < t_a_) return {p1_ + v1_ * t + 0.5 * a1_ * t * t, v1_ + a1_ * t, a1_, 0.0};
  t -= t_a_;
  if (t < t_j_) {
    return {p2_ + v2_ * t + 0.5 * a1_ * t * t - J * t * t * t / 6.0, v2_ + a1_ * t - 0.5 * J * t * t, a1_ - J * t, -J};
  }
  t -= t_j_;
  return {p3_ + v3_ * t, v3_, 0.0, 0.0};
}

ProfileState SoftMotionProfile::evaluate(double t) const {
  if (std::isnan(t)) throw std::invalid_argument("t: time is NaN");
  if (t <= 0.0 || duration_ == 0.0) return {0.0, 0.0, 0.0, 0.0};
  if (t >= duration_) return {distance_, 0.0, 0.0, 0.0};
  if (t <= 0.5 * duration_) return first_half(t);
  // Point symmetry p(T - tau) = D - p(tau): v even, a odd, jerk even about T/2.
  // (jerk: segment 7 is +J like segment 1, so the jerk is mirrored unchanged.)
  const ProfileState m = first_half(duration_ - t);
  return {distance_ - m.position, m.velocity, -m.acceleration, m.jerk};
}

}  // namespace posemotion::motion
