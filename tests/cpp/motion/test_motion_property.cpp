// Seeded randomized property test of motions (issue 3 acceptance). Size: environment
// variable POSEMOTION_PROPERTY_CASES (default 100000; 10000 in sanitizer builds), seed:
// POSEMOTION_PROPERTY_SEED (default 20261213). For every random case (poses with angles
// exactly 0, within 1e-12 of 0 and of pi, exactly pi and uniform; displacements zero, tiny,
// axial or general; limits over 6 decades, norm or per axis):
//   - the path starts at H_B and ends at H_E within 1e-9 m and 1e-9 rad;
//   - sampled angular/linear velocity, acceleration and jerk never exceed any limit by more
//     than 1e-9 relative;
//   - twist, acceleration and jerk agree with central differences of the sampled poses,
//     twists and accelerations;
//   - exp(log(H_E H_B^-1)) == H_E H_B^-1;
//   - screws: the planned duration is compared with the reference search's (the first
//     planner's nested golden sections, ScrewSearch::NestedGolden); the median and largest
//     ratio fast/reference over the searched cases are printed and the largest is bounded.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/rigid.hpp"
#include "geometry/se3.hpp"
#include "motion/motion.hpp"

namespace m = posemotion::motion;
namespace g = posemotion::geometry;

namespace {
constexpr double kPi = 3.14159265358979323846;
// Largest relative increase of a searched screw's duration over the reference search's.
constexpr double kMaxDurationLoss = 1e-2;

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

long env_long(const char* name, long fallback) {
  const char* s = std::getenv(name);
  return s && *s ? std::strtol(s, nullptr, 10) : fallback;
}

struct Case {
  Eigen::Matrix4d H_B, H_E;
  m::MotionLimits limits;
  std::string describe() const {
    std::ostringstream o;
    o.precision(17);
    o << "H_B=\n" << H_B << "\nH_E=\n" << H_E;
    return o.str();
  }
};

class Generator {
 public:
  explicit Generator(unsigned long seed) : rng_(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  double decade(double lo, double hi) { return std::pow(10.0, uniform(lo, hi)); }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  Eigen::Vector3d unit() {
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Vector3d v(n(rng_), n(rng_), n(rng_));
    return v.normalized();
  }
  double angle() {
    switch (pick(8)) {
      case 0: return 0.0;
      case 1: return uniform(0.0, 2e-12);        // within 1e-12 of 0 (both sides of the tolerance)
      case 2: return decade(-12.0, -3.0);        // small
      case 3: return kPi - decade(-12.0, -3.0);  // near pi
      case 4: return kPi - uniform(0.0, 1e-12);  // within 1e-12 of pi
      case 5: return kPi;
      default: return uniform(0.0, kPi);
    }
  }
  m::Limit limit() {
    const double scale = decade(-3.0, 3.0);
    if (pick(2)) return m::Limit::norm(scale);
    return m::Limit::axes({scale * decade(0, 1), scale * decade(0, 1), scale * decade(0, 1)});
  }
  Case make() {
    Case c;
    c.H_B = Eigen::Matrix4d::Identity();
    c.H_B.topLeftCorner<3, 3>() = Eigen::AngleAxisd(uniform(0, kPi), unit()).toRotationMatrix();
    c.H_B.topRightCorner<3, 1>() << uniform(-1, 1), uniform(-1, 1), uniform(-1, 1);
    // Axis-aligned axes exercise the per-axis bounds with s_i = 0 or 1.
    const Eigen::Vector3d n = pick(6) == 0 ? Eigen::Vector3d::Unit(pick(3)) : unit();
    Eigen::Vector3d d;
    switch (pick(5)) {
      case 0: d.setZero(); break;
      case 1: d = decade(-13, -9) * unit(); break;
      case 2: d = uniform(-1, 1) * n; break;
      default: d = decade(-2, 0.3) * unit(); break;
    }
    c.H_E = Eigen::Matrix4d::Identity();
    c.H_E.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle(), n).toRotationMatrix() * c.H_B.topLeftCorner<3, 3>();
    c.H_E.topRightCorner<3, 1>() = c.H_B.topRightCorner<3, 1>() + d;
    c.limits = {limit(), limit(), limit(), limit(), limit(), limit()};
    return c;
  }

 private:
  std::mt19937_64 rng_;
};

double rotation_error(const Eigen::Matrix4d& A, const Eigen::Matrix4d& B) {
  return g::so3_log(A.topLeftCorner<3, 3>() * B.topLeftCorner<3, 3>().transpose()).norm();
}

// Bounds on |w|, |v|, |dw|, |a|, |jw|, |j| used as the scale of the finite-difference
// tolerances (from the profile limits and the helix bounds of profile_limits.hpp).
struct Scales {
  double w, v, aw, a, jw, j;
};
Scales scales_of(const m::Motion& mo) {
  const auto& p = mo.profile();
  const double V = p.v_limit(), A = p.a_limit(), J = p.j_limit();
  if (mo.kind() == m::MotionKind::Linear) return {0, V, 0, A, 0, J};
  const double rho = mo.screw().r.norm(), lam = std::abs(mo.screw().pitch), L = std::hypot(rho, lam);
  return {
      V, V * L, A, std::hypot(A * L, V * V * rho), J, std::hypot(rho * std::hypot(J + V * V * V, 3 * V * A), lam * J)};
}
}  // namespace

TEST(MotionProperty, RandomMotionsEndExactlyStayWithinLimitsAndDifferentiateConsistently) {
  const long cases = env_long("POSEMOTION_PROPERTY_CASES", kDefaultCases);
  Generator gen(static_cast<unsigned long>(env_long("POSEMOTION_PROPERTY_SEED", 20261213)));
  long failures = 0, screws = 0, searched = 0;
  double worst_end_p = 0, worst_end_r = 0, worst_limit = 0, worst_fd = 0, worst_gap = 0;
  std::vector<double> ratios;  // searched screws: duration / reference search's duration
  for (long k = 0; k < cases && failures < 5; ++k) {
    const Case c = gen.make();
    const m::Motion mo(c.H_B, c.H_E, c.limits);
    const Eigen::Matrix4d HB = g::validate_rigid(c.H_B), HE = g::validate_rigid(c.H_E);
    const double T = mo.duration();
    bool ok = true;
    auto fail = [&](const std::string& what) {
      if (ok) ADD_FAILURE() << "case " << k << " (" << m::to_string(mo.kind()) << "): " << what << "\n" << c.describe();
      ok = false;
    };
    if (mo.kind() == m::MotionKind::Screw) ++screws;
    if (mo.profile_limits().searched) ++searched;
    if (mo.kind() == m::MotionKind::Screw) {
      // The certified lower bound must hold (no feasible profile is faster) and the
      // planned duration is compared with it to bound the screw's loss of optimality.
      const double lb = mo.profile_limits().duration_lower_bound;
      if (!(lb > 0.0 && T >= lb * (1 - 1e-12))) fail("duration below its lower bound");
      worst_gap = std::max(worst_gap, T / lb - 1.0);
      if (mo.profile_limits().searched) {
        const m::ProfileLimits ref = m::choose_profile_limits(mo.path(), c.limits, m::ScrewSearch::NestedGolden);
        const double T_ref =
            m::SoftMotionProfile::duration_of(mo.screw().angle, ref.velocity, ref.acceleration, ref.jerk);
        ratios.push_back(T / T_ref);
        if (!(T <= T_ref * (1.0 + kMaxDurationLoss))) {
          fail("duration " + std::to_string(T) + " s exceeds the reference search's " + std::to_string(T_ref) + " s");
        }
      }
    }

    // Start and end poses.
    const Eigen::Matrix4d H0 = mo.pose(0.0), HT = mo.pose(T);
    const double ep = (HT.topRightCorner<3, 1>() - HE.topRightCorner<3, 1>()).norm();
    const double er = rotation_error(HT, HE);
    worst_end_p = std::max(worst_end_p, ep);
    worst_end_r = std::max(worst_end_r, er);
    if (ep > 1e-9 || er > 1e-9) fail("end pose off by " + std::to_string(ep) + " m, " + std::to_string(er) + " rad");
    if ((H0 - HB).cwiseAbs().maxCoeff() > 1e-15) fail("start pose differs");
    if (!(HT.topLeftCorner<3, 3>().transpose() * HT.topLeftCorner<3, 3>()).isIdentity(1e-12)) fail("pose not rigid");

    // exp(log(H)) == H for the relative pose.
    const Eigen::Matrix4d H_rel = HE * g::rigid_inverse(HB);
    if ((g::se3_exp(g::se3_log(H_rel)) - H_rel).cwiseAbs().maxCoeff() > 1e-9) fail("exp(log(H)) != H");

    if (mo.kind() == m::MotionKind::Screw &&
        !m::helix_within_limits(mo.screw(), c.limits, mo.profile().v_limit(), mo.profile().a_limit(),
                                mo.profile().j_limit(), 1e-12)) {
      std::ostringstream o;
      o.precision(17);
      const auto& l = c.limits;
      int which = -1;
      o << "chosen profile limits violate the helix bounds: ratio "
        << m::helix_limit_ratio(mo.screw(), c.limits, mo.profile().v_limit(), mo.profile().a_limit(),
                                mo.profile().j_limit(), &which)
        << " at " << which << " V A J = " << mo.profile().v_limit() << " " << mo.profile().a_limit() << " "
        << mo.profile().j_limit() << " searched " << mo.profile_limits().searched << " rho " << mo.screw().r.norm()
        << " pitch " << mo.screw().pitch << " axis " << mo.screw().axis.transpose() << "\n lv "
        << l.linear_velocity.per_axis << " " << l.linear_velocity.value.transpose() << "\n la "
        << l.linear_acceleration.per_axis << " " << l.linear_acceleration.value.transpose() << "\n lj "
        << l.linear_jerk.per_axis << " " << l.linear_jerk.value.transpose() << "\n w " << l.angular_velocity.per_axis
        << " " << l.angular_velocity.value.transpose() << "\n aw " << l.angular_acceleration.per_axis << " "
        << l.angular_acceleration.value.transpose() << "\n jw " << l.angular_jerk.per_axis << " "
        << l.angular_jerk.value.transpose();
      fail(o.str());
    }

    // Limits at random times, at the switch times and just around them.
    const auto ts = mo.profile().switch_times();
    auto check_limits = [&](double t) {
      const m::SetPoint s = mo.sample(t);
      const std::pair<const m::Limit*, Eigen::Vector3d> checks[6] = {
          {&c.limits.angular_velocity, s.twist.head<3>()},
          {&c.limits.linear_velocity, s.twist.tail<3>()},
          {&c.limits.angular_acceleration, s.acceleration.head<3>()},
          {&c.limits.linear_acceleration, s.acceleration.tail<3>()},
          {&c.limits.angular_jerk, s.jerk.head<3>()},
          {&c.limits.linear_jerk, s.jerk.tail<3>()}};
      for (int q = 0; q < 6; ++q) {
        const m::Limit& l = *checks[q].first;
        const Eigen::Vector3d& x = checks[q].second;
        const double ratio = l.per_axis ? x.cwiseAbs().cwiseQuotient(l.value).maxCoeff() : x.norm() / l.value.x();
        worst_limit = std::max(worst_limit, ratio);
        if (!l.admits(x, 1e-9)) {
          std::ostringstream o;
          o.precision(17);
          o << "limit " << q << " exceeded at t=" << t << " of " << T << ": ratio " << ratio << " value "
            << x.transpose() << " limit " << l.value.transpose() << " per_axis " << l.per_axis << " profile V A J "
            << mo.profile().v_limit() << " " << mo.profile().a_limit() << " " << mo.profile().j_limit() << " axis "
            << mo.screw().axis.transpose() << " rho " << mo.screw().r.norm() << " pitch " << mo.screw().pitch;
          fail(o.str());
        }
      }
    };
    for (int s = 0; s < 16; ++s) check_limits(gen.uniform(0.0, T));
    for (double t : ts) {
      check_limits(t);
      check_limits(t * (1 - 1e-12));
    }

    // Finite differences inside segments (jerk is discontinuous at the switches).
    if (T > 0.0) {
      double seg_min = T;
      for (int q = 0; q < 7; ++q)
        if (ts[q + 1] - ts[q] > 0.0) seg_min = std::min(seg_min, ts[q + 1] - ts[q]);
      const double h = 1e-4 * seg_min;
      const Scales sc = scales_of(mo);
      const double p_mag =
          1.0 + HB.topRightCorner<3, 1>().norm() + HE.topRightCorner<3, 1>().norm() + mo.screw().r.norm();
      for (int q = 0; q < 7; ++q) {
        const double len = ts[q + 1] - ts[q];
        if (len <= 0.0) continue;
        const double t = ts[q] + gen.uniform(0.1, 0.9) * len;
        const Eigen::Matrix4d Hp = mo.pose(t + h), Hm = mo.pose(t - h);
        const m::SetPoint s = mo.sample(t), sp = mo.sample(t + h), sm = mo.sample(t - h);
        const Eigen::Vector3d w_fd =
            g::so3_log(Hp.topLeftCorner<3, 3>() * Hm.topLeftCorner<3, 3>().transpose()) / (2 * h);
        const Eigen::Vector3d v_fd = (Hp.topRightCorner<3, 1>() - Hm.topRightCorner<3, 1>()) / (2 * h);
        const g::Vector6d a_fd = (sp.twist - sm.twist) / (2 * h);
        const g::Vector6d j_fd = (sp.acceleration - sm.acceleration) / (2 * h);
        const double eps = 2.2e-16;
        // Truncation (~(h/segment)^2 and (V h)^2, both <= 1e-8 here) plus rounding / h of
        // the values and of the time argument itself (t carries eps * t, which moves each
        // sampled quantity by its derivative times eps * t).
        const double dt = 4 * eps * (t + T);
        const double errs[6] = {
            (w_fd - s.twist.head<3>()).norm() / (1e-6 * sc.w + (8 * eps + dt * sc.w) / h),
            (v_fd - s.twist.tail<3>()).norm() / (1e-6 * sc.v + (8 * eps * p_mag + dt * sc.v) / h),
            (a_fd.head<3>() - s.acceleration.head<3>()).norm() / (1e-6 * sc.aw + (8 * eps * sc.w + dt * sc.aw) / h),
            (a_fd.tail<3>() - s.acceleration.tail<3>()).norm() / (1e-6 * sc.a + (8 * eps * sc.v + dt * sc.a) / h),
            (j_fd.head<3>() - s.jerk.head<3>()).norm() / (1e-6 * sc.jw + (8 * eps * sc.aw + dt * sc.jw) / h),
            (j_fd.tail<3>() - s.jerk.tail<3>()).norm() / (1e-6 * sc.j + (8 * eps * sc.a + dt * sc.j) / h)};
        for (int e = 0; e < 6; ++e) {
          const double r = std::isnan(errs[e]) ? 0.0 : errs[e];  // 0/0: quantity identically zero
          worst_fd = std::max(worst_fd, r);
          if (r > 1.0) {
            std::ostringstream o;
            o << "finite difference " << e << " disagrees in segment " << q << " at t=" << t << " (error/tolerance "
              << r << ")";
            fail(o.str());
          }
        }
      }
    }
    if (!ok) ++failures;
  }
  std::printf(
      "[property] %ld cases (%ld screws, %ld searched): worst end error %.3g m, "
      "%.3g rad; worst sampled/limit %.12f; worst FD error/tolerance %.3g; "
      "worst screw duration / lower bound - 1: %.3g\n",
      cases, screws, searched, worst_end_p, worst_end_r, worst_limit, worst_fd, worst_gap);
  if (!ratios.empty()) {
    std::sort(ratios.begin(), ratios.end());
    std::printf(
        "[property] searched screws, duration / reference search's: min %.6f median %.6f "
        "p99 %.6f max %.6f (%zu cases)\n",
        ratios.front(), ratios[ratios.size() / 2], ratios[ratios.size() * 99 / 100], ratios.back(), ratios.size());
  }
  EXPECT_EQ(failures, 0);
}
