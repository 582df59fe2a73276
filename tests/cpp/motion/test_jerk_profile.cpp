// The 1-DoF profile from an arbitrary state (jerk_profile.hpp). Its time-optimality is
// checked against Ruckig in tests/python/motion/test_jerk_profile_ruckig.py; here: closed
// cases, input errors, and a seeded property test over random states (size
// POSEMOTION_PROPERTY_CASES, default 100000, 10000 under sanitizers): the end state is the
// target at rest, the profile is continuous, |v|, |a|, |j| stay within the bounds from a safe
// state, it is never slower than stopping and then moving rest to rest, and matches the
// rest-to-rest soft motion profile from rest.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <stdexcept>

#include "motion/jerk_profile.hpp"
#include "motion/soft_motion_profile.hpp"

namespace m = posemotion::motion;

namespace {
#if defined(__SANITIZE_ADDRESS__)
constexpr long kDefaultCases = 10000;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr long kDefaultCases = 10000;
#else
constexpr long kDefaultCases = 100000;
#endif
#else
constexpr long kDefaultCases = 100000;
#endif

long cases() {
  const char* s = std::getenv("POSEMOTION_PROPERTY_CASES");
  return s && *s ? std::strtol(s, nullptr, 10) : kDefaultCases;
}

double rest_to_rest(double from, double to, const m::ProfileBounds& b) {
  return m::SoftMotionProfile::duration_of(std::abs(to - from), b.velocity, b.acceleration, b.jerk);
}
}  // namespace

TEST(JerkProfile, FromRestEqualsTheSoftMotionProfile) {
  for (double D : {1e-4, 0.05, 0.3, 2.0, 40.0}) {
    const m::ProfileBounds b{0.7, 1.3, 4.0};
    const m::JerkProfile p = m::plan_to_rest(0.0, 0.0, 0.0, D, b);
    const m::SoftMotionProfile s(D, b.velocity, b.acceleration, b.jerk);
    EXPECT_NEAR(p.duration(), s.duration(), 1e-12 * s.duration()) << D;
    for (int i = 0; i <= 20; ++i) {
      const double t = s.duration() * i / 20.0;
      EXPECT_NEAR(p.evaluate(t).position, s.evaluate(t).position, 1e-12 * D) << D << " " << t;
      EXPECT_NEAR(p.evaluate(t).velocity, s.evaluate(t).velocity, 1e-12) << D << " " << t;
    }
  }
}

TEST(JerkProfile, StopFromConstantVelocity) {
  // From (v, 0) with V = v, A^2/J < v: jerk -J for A/J, plateau, +J for A/J; duration
  // v/A + A/J, distance v T / 2 (point-symmetric velocity).
  const double v = 2.0, A = 1.0, J = 4.0;
  const m::JerkProfile p = m::plan_stop(1.0, v, 0.0, {v, A, J});
  EXPECT_NEAR(p.duration(), v / A + A / J, 1e-14);
  EXPECT_NEAR(p.end().position, 1.0 + v * p.duration() / 2.0, 1e-13);
  EXPECT_EQ(p.end().velocity, 0.0);
  ASSERT_EQ(p.segments().size(), 3u);
  EXPECT_EQ(p.segments()[0].jerk, -J);
  EXPECT_EQ(p.segments()[2].jerk, J);
}

TEST(JerkProfile, TargetBehindReverses) {
  // Moving forward at V with the target at the start: stop, come back.
  const m::ProfileBounds b{1.0, 2.0, 10.0};
  const m::JerkProfile p = m::plan_to_rest(0.0, 1.0, 0.0, 0.0, b);
  double v_min = 0.0;
  for (int i = 0; i <= 1000; ++i) v_min = std::min(v_min, p.evaluate(p.duration() * i / 1000.0).velocity);
  EXPECT_LT(v_min, -0.1);
  EXPECT_EQ(p.end().position, 0.0);
  EXPECT_GT(p.duration(), m::plan_stop(0.0, 1.0, 0.0, b).duration());
}

TEST(JerkProfile, OutsideTheAccelerationBoundBrakesAtFullJerk) {
  const m::ProfileBounds b{10.0, 1.0, 5.0};
  const m::JerkProfile p = m::plan_to_rest(0.0, 0.0, 3.0, 5.0, b);
  EXPECT_EQ(p.segments().front().jerk, -5.0);
  EXPECT_NEAR(p.segments().front().duration, 2.0 / 5.0, 1e-15);
  for (int i = 1; i <= 200; ++i) {
    const double t = 0.4 + (p.duration() - 0.4) * i / 200.0;
    EXPECT_LE(std::abs(p.evaluate(t).acceleration), 1.0 + 1e-12) << t;
  }
}

TEST(JerkProfile, BadInputNamesTheArgument) {
  const m::ProfileBounds b{1.0, 1.0, 1.0};
  EXPECT_THROW(m::plan_to_rest(0.0, NAN, 0.0, 1.0, b), std::invalid_argument);
  EXPECT_THROW(m::plan_to_rest(0.0, 0.0, 0.0, INFINITY, b), std::invalid_argument);
  EXPECT_THROW(m::plan_to_rest(0.0, 0.0, 0.0, 1.0, {0.0, 1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(m::plan_stop(0.0, 0.0, 0.0, {1.0, -1.0, 1.0}), std::invalid_argument);
  try {
    m::plan_to_rest(0.0, 0.0, NAN, 1.0, b);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(m::plan_to_rest(0.0, 0.0, 0.0, 1.0, b).evaluate(NAN), std::invalid_argument);
}

TEST(JerkProfile, PropertyRandomSafeStates) {
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto log_uniform = [&](double lo, double hi) { return std::pow(10.0, lo + (hi - lo) * u(rng)); };
  const long n = cases();
  long checked = 0, reversals = 0, stops = 0;
  double worst_limit = 0.0, worst_gap = 0.0, worst_end = 0.0;
  for (long k = 0; k < n; ++k) {
    const m::ProfileBounds b{log_uniform(-3, 3), log_uniform(-3, 3), log_uniform(-3, 3)};
    const double V = b.velocity, A = b.acceleration, J = b.jerk;
    double v = V * (2.0 * u(rng) - 1.0), a = A * (2.0 * u(rng) - 1.0);
    switch (k % 6) {
      case 1: v = u(rng) < 0.5 ? -V : V; break;
      case 2: a = u(rng) < 0.5 ? -A : A; break;
      case 3: v = 0.0; break;
      case 4: a = 0.0; break;
      default: break;
    }
    // Safe states only: a trajectory within the bounds can bring a to zero within V.
    if (!m::state_is_safe(v, a, b, 0.0)) {
      a = std::copysign(std::min(std::abs(a), std::sqrt(J * V)), a);  // a^2/(2J) <= V/2
      const double v_stop = v + a * std::abs(a) / (2.0 * J);
      if (std::abs(v_stop) > V) v -= v_stop - std::copysign(V, v_stop);
    }
    if (!m::state_is_safe(v, a, b, 1e-12)) continue;
    const double scale = V * V / A + A * V / J + v * v / A;
    const double p0 = scale * (2.0 * u(rng) - 1.0);
    const double target = p0 + (u(rng) < 0.5 ? -1.0 : 1.0) * log_uniform(-6, 2) * scale;
    const bool stop = k % 7 == 0;
    const m::JerkProfile p = stop ? m::plan_stop(p0, v, a, b) : m::plan_to_rest(p0, v, a, target, b);
    ++checked;
    stops += stop;
    // Start and end states.
    const m::ProfileState s0 = p.evaluate(0.0), e = p.evaluate(p.duration());
    ASSERT_EQ(s0.position, p0);
    ASSERT_EQ(s0.velocity, v);
    ASSERT_EQ(s0.acceleration, a);
    ASSERT_EQ(e.velocity, 0.0);
    ASSERT_EQ(e.acceleration, 0.0);
    if (!stop) ASSERT_EQ(e.position, target);
    // Continuity: the integrated state at the end of the last segment equals the end state.
    const auto& t_sw = p.switch_times();
    if (!p.segments().empty()) {
      // (Integrated here from the last segment's start: a time one ulp before the end would
      // differ by J ulp(T) in acceleration.)
      const m::JerkSegment& sl = p.segments().back();
      const m::ProfileState l0 = p.evaluate(t_sw[t_sw.size() - 2]);
      const double h = sl.duration;
      const m::ProfileState last{
          l0.position + l0.velocity * h + 0.5 * l0.acceleration * h * h + sl.jerk * h * h * h / 6.0,
          l0.velocity + l0.acceleration * h + 0.5 * sl.jerk * h * h, l0.acceleration + sl.jerk * h, sl.jerk};
      // Relative to the positions involved (their own rounding is 1e-16 of that).
      const double span = std::abs(target - p0) + std::abs(v) * p.duration() + std::abs(p0) + std::abs(target);
      const double gap_p = std::abs(last.position - e.position) / span;
      const double gap = std::max({gap_p, std::abs(last.velocity) / V, std::abs(last.acceleration) / A});
      worst_end = std::max(worst_end, gap);
      ASSERT_LE(gap, 1e-9) << "p0=" << p0 << " v=" << v << " a=" << a << " target=" << target << " V=" << V
                           << " A=" << A << " J=" << J;
    }
    for (std::size_t i = 1; i + 1 < t_sw.size(); ++i) {
      // Left limit at a switch time, integrated from the previous segment's start.
      const m::JerkSegment& sp = p.segments()[i - 1];
      const m::ProfileState l0 = p.evaluate(t_sw[i - 1]), r = p.evaluate(t_sw[i]);
      const double h = sp.duration;
      const double lv = l0.velocity + l0.acceleration * h + 0.5 * sp.jerk * h * h, la = l0.acceleration + sp.jerk * h;
      const double gap = std::max(std::abs(lv - r.velocity) / V, std::abs(la - r.acceleration) / A);
      worst_gap = std::max(worst_gap, gap);
      ASSERT_LE(gap, 1e-9) << "p0=" << p0 << " v=" << v << " a=" << a << " target=" << target << " V=" << V
                           << " A=" << A << " J=" << J << " switch " << i << " stop " << stop;
    }
    // Bounds: at every switch time and 8 points per segment (the extremes of v are at the
    // zeros of a, inside a segment of nonzero jerk).
    for (std::size_t i = 0; i + 1 < t_sw.size(); ++i) {
      for (int q = 0; q <= 8; ++q) {
        const double t = t_sw[i] + (t_sw[i + 1] - t_sw[i]) * q / 8.0;
        const m::ProfileState s = p.evaluate(t);
        worst_limit = std::max({worst_limit, std::abs(s.velocity) / V - 1.0, std::abs(s.acceleration) / A - 1.0,
                                std::abs(s.jerk) / J - 1.0});
      }
      const m::JerkSegment& seg = p.segments()[i];
      const m::ProfileState s = p.evaluate(t_sw[i]);
      if (seg.jerk != 0.0) {
        const double tz = -s.acceleration / seg.jerk;  // a = 0 inside the segment: v extreme
        if (tz > 0.0 && tz < seg.duration)
          worst_limit = std::max(worst_limit, std::abs(p.evaluate(t_sw[i] + tz).velocity) / V - 1.0);
      }
    }
    ASSERT_LE(worst_limit, 1e-9) << "p0=" << p0 << " v=" << v << " a=" << a << " target=" << target << " V=" << V
                                 << " A=" << A << " J=" << J;
    if (!stop) {
      // Never slower than stop-and-go (the stop, then rest to rest back to the target).
      const m::JerkProfile halt = m::plan_stop(p0, v, a, b);
      const double go = halt.duration() + rest_to_rest(halt.end().position, target, b);
      ASSERT_LE(p.duration(), go * (1.0 + 1e-9))
          << "p0=" << p0 << " v=" << v << " a=" << a << " target=" << target << " V=" << V << " A=" << A << " J=" << J;
      double v_min = 0.0, v_max = 0.0;
      for (int q = 0; q <= 16; ++q) {
        const double vq = p.evaluate(p.duration() * q / 16.0).velocity;
        v_min = std::min(v_min, vq);
        v_max = std::max(v_max, vq);
      }
      reversals += v_min < 0.0 && v_max > 0.0;
    }
  }
  EXPECT_GE(checked, n * 9 / 10);
  EXPECT_GT(reversals, checked / 50);
  EXPECT_GT(stops, checked / 10);
  EXPECT_LE(worst_gap, 1e-9);
  std::printf(
      "jerk profile property: %ld cases (%ld stops, %ld with reversal), worst limit excess %.2e, "
      "worst junction gap %.2e, worst end gap %.2e\n",
      checked, stops, reversals, worst_limit, worst_gap, worst_end);
}
