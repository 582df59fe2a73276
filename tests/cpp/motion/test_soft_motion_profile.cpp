// The 7-segment jerk-limited profile (cpp/motion/soft_motion_profile.hpp): the three
// cases, the corrected case-2 closed form, the sqrt(J V) clamp, continuity, limits and
// the end position. (Time optimality against Ruckig: tests/python/test_motion_ruckig.py.)
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "motion/soft_motion_profile.hpp"

using posemotion::motion::ProfileState;
using posemotion::motion::SoftMotionProfile;

namespace {
// Forward Euler-free check: integrate the piecewise-constant jerk exactly, segment by
// segment, from the switch times, independently of the class's own tables.
ProfileState integrate(const SoftMotionProfile& p, double t_end) {
  const auto ts = p.switch_times();
  const double J = p.j_limit();
  const double jerk[7] = {J, 0, -J, 0, -J, 0, J};
  double x = 0, v = 0, a = 0;
  for (int k = 0; k < 7; ++k) {
    if (ts[k] >= t_end) break;
    const double dt = std::min(ts[k + 1], t_end) - ts[k];
    if (dt <= 0) continue;  // empty segment (T_a or T_v zero)
    x += v * dt + a * dt * dt / 2 + jerk[k] * dt * dt * dt / 6;
    v += a * dt + jerk[k] * dt * dt / 2;
    a += jerk[k] * dt;
    if ((k == 2 || k == 6) && t_end >= ts[k + 1]) a = 0.0;  // exact zero, not rounding, before the cruise
  }
  return {x, v, a, 0.0};
}
}  // namespace

TEST(SoftMotionProfile, CruiseCaseMatchesClosedForm) {
  const double D = 10, V = 1, A = 0.5, J = 2;  // D_thr1 = 1/0.5 + 0.5/2 = 2.25
  SoftMotionProfile p(D, V, A, J);
  EXPECT_DOUBLE_EQ(p.t_j(), A / J);
  EXPECT_DOUBLE_EQ(p.t_a(), V / A - A / J);
  EXPECT_NEAR(p.t_v(), (D - 2.25) / V, 1e-15);
  EXPECT_NEAR(p.duration(), 4 * p.t_j() + 2 * p.t_a() + p.t_v(), 1e-15);
  EXPECT_NEAR(p.peak_velocity(), V, 1e-15);
}

TEST(SoftMotionProfile, CaseTwoUsesTheCorrectedRoot) {
  const double V = 1, A = 0.5, J = 2, D = 1.0;  // D_thr2 = 2 A^3/J^2 = 0.0625 <= D < 2.25
  SoftMotionProfile p(D, V, A, J);
  const double t_j = A / J;
  const double t_a = std::sqrt(t_j * t_j / 4 + D / A) - 1.5 * t_j;
  const double report_typo = std::sqrt(A * A / (4 * J) + D / A) - 1.5 * A / J;  // algorithm 3
  EXPECT_NEAR(p.t_a(), t_a, 1e-14);
  EXPECT_GT(std::abs(report_typo - t_a), 1e-3);  // the typo gives a different (wrong) profile
  EXPECT_DOUBLE_EQ(p.t_v(), 0.0);
  // The corrected root reaches D exactly (integrated independently), the typo does not.
  EXPECT_NEAR(integrate(p, p.duration()).position, D, 1e-13);
  const double T_typo = 4 * t_j + 2 * report_typo;
  const double v_peak = A * (t_j + report_typo);
  const double D_typo = v_peak * T_typo / 2;  // symmetric profile covers v_peak * T / 2
  EXPECT_GT(std::abs(D_typo - D), 1e-3);
}

TEST(SoftMotionProfile, ShortDistanceUsesCubeRoot) {
  const double V = 1, A = 0.5, J = 2, D = 1e-3;  // below D_thr2
  SoftMotionProfile p(D, V, A, J);
  EXPECT_NEAR(p.t_j(), std::cbrt(D / (2 * J)), 1e-16);
  EXPECT_DOUBLE_EQ(p.t_a(), 0.0);
  EXPECT_DOUBLE_EQ(p.t_v(), 0.0);
  EXPECT_NEAR(p.evaluate(p.duration()).position, D, 1e-18);
  EXPECT_LE(p.peak_acceleration(), A);
}

TEST(SoftMotionProfile, ClampsAccelerationToSqrtJV) {
  // A = 10 > sqrt(J V) = 2: without the clamp T_a = V/A - A/J would be negative.
  SoftMotionProfile p(100, 2, 10, 2);
  EXPECT_DOUBLE_EQ(p.a_limit(), 2.0);
  EXPECT_DOUBLE_EQ(p.t_a(), 0.0);
  EXPECT_NEAR(p.peak_velocity(), 2.0, 1e-15);
}

TEST(SoftMotionProfile, ContinuousWithinLimitsAndEndsAtDistance) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> e(-3, 3);
  for (int c = 0; c < 2000; ++c) {
    const double D = std::pow(10, e(rng)), V = std::pow(10, e(rng)), A = std::pow(10, e(rng)), J = std::pow(10, e(rng));
    SoftMotionProfile p(D, V, A, J);
    const double T = p.duration();
    EXPECT_EQ(p.evaluate(T).position, D);
    EXPECT_EQ(p.evaluate(2 * T).position, D);
    EXPECT_EQ(p.evaluate(-1).velocity, 0.0);
    const auto ts = p.switch_times();
    for (int k = 1; k < 7; ++k) {  // continuity of p, v, a across every switch
      const double dt = 1e-9 * T;
      const ProfileState l = p.evaluate(ts[k] - dt), r = p.evaluate(ts[k] + dt);
      // Lipschitz bounds over the 2 dt gap; a jump at a switch would exceed them.
      EXPECT_NEAR(l.position, r.position, 2.1 * dt * V + 1e-12 * D);
      EXPECT_NEAR(l.velocity, r.velocity, 2.1 * dt * A + 1e-12 * V);
      EXPECT_NEAR(l.acceleration, r.acceleration, 2.1 * dt * J + 1e-12 * A);
    }
    for (int s = 0; s <= 200; ++s) {
      const double t = T * s / 200.0;
      const ProfileState st = p.evaluate(t);
      ASSERT_LE(st.velocity, V * (1 + 1e-12));
      ASSERT_GE(st.velocity, -1e-12 * V);
      ASSERT_LE(std::abs(st.acceleration), A * (1 + 1e-12));
      ASSERT_LE(std::abs(st.jerk), J);
      const ProfileState ref = integrate(p, t);
      // The reference's absolute switch times carry ~eps * T of rounding each, which
      // it integrates through segments 5-7.
      const double ref_time_error = 8 * 2.2e-16 * T;
      ASSERT_NEAR(st.position, ref.position, 1e-9 * D + ref_time_error * (V + J * std::pow(p.t_a() + 2 * p.t_j(), 2)));
      ASSERT_NEAR(st.velocity, ref.velocity, 1e-9 * V + ref_time_error * J * (p.t_a() + 2 * p.t_j()));
    }
  }
}

TEST(SoftMotionProfile, ZeroDistanceAndBadInput) {
  SoftMotionProfile z(0.0, 1, 1, 1);
  EXPECT_EQ(z.duration(), 0.0);
  EXPECT_EQ(z.evaluate(0.5).position, 0.0);
  EXPECT_THROW(SoftMotionProfile(-1, 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(SoftMotionProfile(1, 0, 1, 1), std::invalid_argument);
  EXPECT_THROW(SoftMotionProfile(1, 1, -1, 1), std::invalid_argument);
  EXPECT_THROW(SoftMotionProfile(1, 1, 1, std::nan("")), std::invalid_argument);
  EXPECT_THROW(SoftMotionProfile(1, 1, 1, INFINITY), std::invalid_argument);
  EXPECT_THROW(SoftMotionProfile(1, 1, 1, 1).evaluate(std::nan("")), std::invalid_argument);
}
