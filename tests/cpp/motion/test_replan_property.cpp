// Seeded property test of motions re-planned from a moving state (Motion::stop_at,
// Motion::replan, Motion::from_state) with limits on a tool point. Size:
// POSEMOTION_PROPERTY_CASES (default 100000; 10000 in sanitizer builds), seed
// POSEMOTION_PROPERTY_SEED. For every random motion (linear, rotation, screw; limits norm
// or per axis over 6 decades; the limited point the origin or up to 0.5 m away) and random
// time t on it, one of: the shortest stop, the same goal again, a new goal on the path
// (ahead or behind), the current pose as goal (Motion::replan), and from the sampled state
// alone (Motion::from_state, the path derived again from the poses) a goal on the path or
// the current pose. Then:
//   - pose, twist and acceleration at the new motion's start equal the old motion's at t
//     (1e-9 relative, 1e-9 m and rad);
//   - it ends at the goal (1e-9 m and rad) at rest;
//   - angular velocity, acceleration and jerk and the tool point's linear velocity,
//     acceleration and jerk (from the rigid-body formulas below, checked against central
//     differences of the point's position) never exceed a limit by more than 1e-9
//     relative, on the new motion and on the old one;
//   - for linear motions, continuing to the same goal is never slower than the rest of the
//     original plan (both use the same exact bounds, and the new plan is time-optimal).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>

#include "geometry/rigid.hpp"
#include "geometry/se3.hpp"
#include "motion/motion.hpp"

namespace m = posemotion::motion;
namespace g = posemotion::geometry;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRel = 1e-9;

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

// Kinematics of the point r_tool fixed to the moving frame. With r = R r_tool (world), dr/dt
// = w x r, so
//   v_p = v + w x r
//   a_p = a + dw x r + w x (w x r)
//   j_p = j + ddw x r + 2 dw x (w x r) + w x (dw x r) + w x (w x (w x r))
// (differentiating dw x r gives ddw x r + dw x (w x r); differentiating w x (w x r) gives
// dw x (w x r) + w x (dw x r) + w x (w x (w x r))).
struct PointState {
  Eigen::Vector3d p, v, a, j;
};
PointState point_state(const m::SetPoint& s, const Eigen::Vector3d& r_tool) {
  const Eigen::Vector3d r = s.pose.topLeftCorner<3, 3>() * r_tool;
  const Eigen::Vector3d w = s.twist.head<3>(), dw = s.acceleration.head<3>(), ddw = s.jerk.head<3>();
  const Eigen::Vector3d wr = w.cross(r), dwr = dw.cross(r);
  PointState out;
  out.p = s.pose.topRightCorner<3, 1>() + r;
  out.v = s.twist.tail<3>() + wr;
  out.a = s.acceleration.tail<3>() + dwr + w.cross(wr);
  out.j = s.jerk.tail<3>() + ddw.cross(r) + 2.0 * dw.cross(wr) + w.cross(dwr) + w.cross(w.cross(wr));
  return out;
}

// Largest ratio of a sampled quantity to its limit (per axis or norm), minus 1.
double excess(const m::Limit& l, const Eigen::Vector3d& x) {
  if (!l.per_axis) return x.norm() / l.value.x() - 1.0;
  double e = -1.0;
  for (int i = 0; i < 3; ++i) e = std::max(e, std::abs(x[i]) / l.value[i] - 1.0);
  return e;
}

double limit_excess(const m::SetPoint& s, const m::MotionLimits& l) {
  const PointState p = point_state(s, l.point);
  return std::max({excess(l.angular_velocity, s.twist.head<3>()),
                   excess(l.angular_acceleration, s.acceleration.head<3>()), excess(l.angular_jerk, s.jerk.head<3>()),
                   excess(l.linear_velocity, p.v), excess(l.linear_acceleration, p.a), excess(l.linear_jerk, p.j)});
}

double rotation_error(const Eigen::Matrix4d& A, const Eigen::Matrix4d& B) {
  return g::so3_log(A.topLeftCorner<3, 3>() * B.topLeftCorner<3, 3>().transpose()).norm();
}

class Generator {
 public:
  explicit Generator(unsigned long seed) : rng_(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  double decade(double lo, double hi) { return std::pow(10.0, uniform(lo, hi)); }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  Eigen::Vector3d unit() {
    std::normal_distribution<double> n(0.0, 1.0);
    return Eigen::Vector3d(n(rng_), n(rng_), n(rng_)).normalized();
  }
  m::Limit limit(double scale) {
    if (pick(2)) return m::Limit::norm(scale);
    return m::Limit::axes({scale * decade(0, 1), scale * decade(0, 1), scale * decade(0, 1)});
  }
  void make(Eigen::Matrix4d* H_B, Eigen::Matrix4d* H_E, m::MotionLimits* lim) {
    *H_B = Eigen::Matrix4d::Identity();
    H_B->topLeftCorner<3, 3>() = Eigen::AngleAxisd(uniform(0, kPi), unit()).toRotationMatrix();
    H_B->topRightCorner<3, 1>() << uniform(-1, 1), uniform(-1, 1), uniform(-1, 1);
    const Eigen::Vector3d n = pick(6) == 0 ? Eigen::Vector3d::Unit(pick(3)) : unit();
    const int kind = pick(4);  // 0 linear, 1 rotation, 2-3 screw
    const double angle = kind == 0 ? 0.0 : uniform(0.05, kPi * 0.98);
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    if (kind == 0) d = decade(-2, 0.3) * unit();
    if (kind >= 2) d = pick(3) == 0 ? uniform(-1, 1) * n : decade(-2, 0.3) * unit();
    *H_E = Eigen::Matrix4d::Identity();
    H_E->topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, n).toRotationMatrix() * H_B->topLeftCorner<3, 3>();
    H_E->topRightCorner<3, 1>() = H_B->topRightCorner<3, 1>() + d;
    // Linear and angular limits of comparable time scales (each over 2 decades around one
    // random scale) so that both kinds of limit bind.
    const double vs = decade(-2, 1), as = vs * decade(-1, 1), js = as * decade(-1, 2);
    *lim = {limit(vs * decade(-1, 1)), limit(as * decade(-1, 1)), limit(js * decade(-1, 1)),
            limit(vs * decade(-1, 1)), limit(as * decade(-1, 1)), limit(js * decade(-1, 1))};
    if (pick(3)) lim->point = Eigen::Vector3d(uniform(-0.5, 0.5), uniform(-0.5, 0.5), uniform(-0.5, 0.5));
  }

 private:
  std::mt19937_64 rng_;
};
}  // namespace

TEST(ReplanProperty, MovingStatesStayContinuousAndWithinLimits) {
  const long cases = env_long("POSEMOTION_PROPERTY_CASES", kDefaultCases);
  Generator gen(static_cast<unsigned long>(env_long("POSEMOTION_PROPERTY_SEED", 20261216)));
  long failures = 0, counts[6] = {0, 0, 0, 0, 0, 0}, screws = 0, point_cases = 0;
  double worst_limit = -1.0, worst_cont = 0.0, worst_end = 0.0, worst_fd = 0.0;
  for (long k = 0; k < cases && failures < 5; ++k) {
    Eigen::Matrix4d H_B, H_E;
    m::MotionLimits lim;
    gen.make(&H_B, &H_E, &lim);
    const m::Motion mo(H_B, H_E, lim);
    const double T = mo.duration();
    const double t = gen.pick(20) == 0 ? 0.0 : gen.uniform(0.0, T);
    const int action = static_cast<int>(k % 6);
    auto describe = [&] {  // only on failure: formatting every case would dominate the run time
      std::ostringstream desc;
      desc.precision(17);
      desc << "case " << k << " kind " << m::to_string(mo.kind()) << " action " << action << " t " << t << " of " << T
           << "\nH_B=\n"
           << H_B << "\nH_E=\n"
           << H_E << "\npoint " << lim.point.transpose();
      return desc.str();
    };
    bool ok = true;
    auto fail = [&](const std::string& what) {
      if (ok) ADD_FAILURE() << what << "\n" << describe();
      ok = false;
    };
    const m::ProfileState q = mo.coordinate_state(t);
    const double q_end = mo.kind() == m::MotionKind::Linear ? mo.path().length : mo.screw().angle;
    Eigen::Matrix4d goal = H_E;
    m::Motion nm = mo;
    try {
      switch (action) {
        case 0: nm = mo.stop_at(t); break;
        case 1: nm = mo.replan(t, H_E); break;
        case 2: {
          const double span = mo.kind() == m::MotionKind::Linear ? 1.5 * q_end : 0.9 * kPi;
          goal = mo.pose_at_coordinate(q.position + gen.uniform(-span, span));
          nm = mo.replan(t, goal);
          break;
        }
        case 3:
          goal = mo.pose(t);
          nm = mo.replan(t, goal);
          break;
        case 4: {
          // From the sampled state alone (the path derived again from the poses), to a goal
          // on the path at least 0.05 of it (or 0.1 rad) away.
          const bool lin = mo.kind() == m::MotionKind::Linear;
          const double span = lin ? 1.5 * q_end : 0.9 * kPi, gap = lin ? 0.05 * q_end : 0.1;
          const double d = gen.uniform(gap, span) * (gen.pick(2) ? 1.0 : -1.0);
          goal = mo.pose_at_coordinate(q.position + d);
          const m::SetPoint s = mo.sample(t);
          nm = m::Motion::from_state(s.pose, goal, lim, s.twist, s.acceleration);
          break;
        }
        default: {
          // From the sampled state alone, to the current pose: the path is the twist's screw.
          const m::SetPoint s = mo.sample(t);
          goal = s.pose;
          nm = m::Motion::from_state(s.pose, goal, lim, s.twist, s.acceleration);
          break;
        }
      }
    } catch (const std::exception& e) {
      fail(std::string("re-planning threw: ") + e.what());
      ++failures;
      continue;
    }
    ++counts[action];
    screws += mo.kind() == m::MotionKind::Screw;
    point_cases += lim.point.norm() > 0.0;
    const double Tn = nm.duration();

    // Continuity with the old motion at t.
    const m::SetPoint a = mo.sample(t), b = nm.sample(0.0);
    const double dp = (a.pose.topRightCorner<3, 1>() - b.pose.topRightCorner<3, 1>()).norm();
    const double dr = rotation_error(a.pose, b.pose);
    const double dtw = (a.twist - b.twist).norm() / (a.twist.norm() + 1e-300);
    // Acceleration relative to its own size or, where it is zero (cruise), to the scale of the
    // coordinate's acceleration bound along the path (|dT/dq| <= 1 + rho + |lambda|).
    const double L = 1.0 + mo.screw().r.norm() + std::abs(mo.screw().pitch);
    const double acc_scale = a.acceleration.norm() + mo.profile_limits().acceleration * L;
    const double dacc = (a.acceleration - b.acceleration).norm() / acc_scale;
    const double cont = std::max({dp, dr, a.twist.norm() > 0 ? dtw : (b.twist.norm() > 0 ? 1.0 : 0.0), dacc});
    worst_cont = std::max(worst_cont, cont);
    if (!(cont <= kRel)) {
      std::ostringstream o;
      o.precision(17);
      o << "discontinuous at the junction: " << cont << " (position " << dp << " m, rotation " << dr
        << " rad)\n twist old " << a.twist.transpose() << "\n twist new " << b.twist.transpose()
        << "\n acceleration old " << a.acceleration.transpose() << "\n acceleration new " << b.acceleration.transpose();
      fail(o.str());
    }

    // End at the goal (a stop: where its own end pose says), at rest.
    const m::SetPoint e = nm.sample(Tn);
    const Eigen::Matrix4d target = action == 0 ? nm.end_pose() : goal;
    const double end_err = std::max((e.pose.topRightCorner<3, 1>() - target.topRightCorner<3, 1>()).norm(),
                                    rotation_error(e.pose, target));
    worst_end = std::max(worst_end, end_err);
    if (!(end_err <= 1e-9)) fail("ends " + std::to_string(end_err) + " away from the goal");
    if (!(e.twist.isZero(0.0) && e.acceleration.isZero(0.0))) fail("does not end at rest");
    if (action == 0 && !(nm.coordinate_state(Tn).velocity == 0.0)) fail("stop does not stop");

    // Limits on the new motion (switch times, just after them, and random times) and the old.
    double ex = -1.0;
    for (double ts : nm.jerk_profile().switch_times()) {
      ex = std::max(ex, limit_excess(nm.sample(ts), lim));
      ex = std::max(ex, limit_excess(nm.sample(ts + 1e-9 * Tn), lim));
    }
    for (int i = 0; i < 12; ++i) ex = std::max(ex, limit_excess(nm.sample(gen.uniform(0.0, Tn)), lim));
    for (int i = 0; i < 4; ++i) ex = std::max(ex, limit_excess(mo.sample(gen.uniform(0.0, T)), lim));
    worst_limit = std::max(worst_limit, ex);
    if (!(ex <= kRel)) {
      std::ostringstream o;
      o.precision(17);
      const m::ProfileState s0 = nm.coordinate_state(0.0);
      o << "a limit is exceeded by " << ex << " relative; new bounds " << nm.profile_limits().velocity << " "
        << nm.profile_limits().acceleration << " " << nm.profile_limits().jerk << " (old "
        << mo.profile_limits().velocity << " " << mo.profile_limits().acceleration << " " << mo.profile_limits().jerk
        << "), state " << s0.velocity << " " << s0.acceleration << " duration " << Tn << " searched "
        << nm.profile_limits().searched << " kind " << m::to_string(nm.kind()) << " rho/pitch old "
        << mo.limited_path().screw.r.norm() << " " << mo.limited_path().screw.pitch << " new "
        << nm.limited_path().screw.r.norm() << " " << nm.limited_path().screw.pitch << " angle new "
        << nm.path().screw.angle << " axis old " << mo.path().screw.axis.transpose() << " new "
        << nm.path().screw.axis.transpose() << " limits v " << lim.linear_velocity.per_axis << " "
        << lim.linear_velocity.value.transpose() << " w " << lim.angular_velocity.value.transpose();
      fail(o.str());
    }

    // The point formulas against central differences of the point's position.
    if (Tn > 0.0) {
      const double tc = gen.uniform(0.1, 0.9) * Tn, h = 1e-5 * Tn;
      const PointState pc = point_state(nm.sample(tc), lim.point);
      const PointState pp = point_state(nm.sample(tc + h), lim.point), pm = point_state(nm.sample(tc - h), lim.point);
      const Eigen::Vector3d fd_v = (pp.p - pm.p) / (2 * h), fd_a = (pp.v - pm.v) / (2 * h);
      // Scales: the value, the truncation error of the difference and the rounding of its
      // operands (positions near 1 m, velocities near |v|).
      const double sv = pc.v.norm() + pc.a.norm() * h + pc.j.norm() * h * h + 1e-13 * (pc.p.norm() + 1.0) / h;
      const double sa = pc.a.norm() + pc.j.norm() * h + 1e-13 * (pc.v.norm() + pc.a.norm() * h) / h + 1e-300;
      const double fd = std::max((fd_v - pc.v).norm() / sv, (fd_a - pc.a).norm() / sa);
      // Jerk switches inside [tc - h, tc + h] break the second difference: skip those.
      bool smooth = true;
      for (double ts : nm.jerk_profile().switch_times()) smooth = smooth && std::abs(ts - tc) > 1.5 * h;
      if (smooth) {
        worst_fd = std::max(worst_fd, fd);
        if (!(fd <= 1e-3)) {
          std::ostringstream o;
          o.precision(17);
          o << "point derivatives disagree with central differences: " << fd << " v " << pc.v.transpose() << " fd "
            << fd_v.transpose() << " a " << pc.a.transpose() << " fd " << fd_a.transpose() << " h " << h;
          fail(o.str());
        }
      }
    }

    // Linear motions: continuing to the same goal is time-optimal, so never slower.
    if (action == 1 && mo.kind() == m::MotionKind::Linear && !(Tn <= (T - t) * (1.0 + 1e-9) + 1e-12)) {
      std::ostringstream o;
      o.precision(17);
      o << "continuing is slower than the rest of the plan: " << Tn << " > " << T - t << " state " << q.position << " "
        << q.velocity << " " << q.acceleration << " to " << q_end << " bounds " << mo.profile_limits().velocity << " "
        << mo.profile_limits().acceleration << " " << mo.profile_limits().jerk << "\n old switch";
      for (double s : mo.profile().switch_times()) o << " " << s;
      o << "\n new segments";
      for (const auto& s : nm.jerk_profile().segments()) o << " (" << s.duration << ", " << s.jerk << ")";
      fail(o.str());
    }
    if (!ok) ++failures;
  }
  std::printf(
      "replan property: %ld stops, %ld same goal, %ld goal on the path, %ld current pose, from the state "
      "alone %ld to a goal on the path and %ld to the current pose (%ld screws, %ld with an offset point); "
      "worst limit excess %.2e, continuity %.2e, end %.2e m/rad, point FD %.2e\n",
      counts[0], counts[1], counts[2], counts[3], counts[4], counts[5], screws, point_cases, worst_limit, worst_cont,
      worst_end, worst_fd);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(counts[0] + counts[1] + counts[2] + counts[3] + counts[4] + counts[5], cases);
}

TEST(ReplanProperty, PointOffTheAxisOfARotationIsLimited) {
  // A pure rotation about the origin: the origin does not move, a point 0.5 m away moves on a
  // circle and its speed (0.5 |w|) binds before the angular limit.
  Eigen::Matrix4d H_B = Eigen::Matrix4d::Identity(), H_E = Eigen::Matrix4d::Identity();
  H_E.topLeftCorner<3, 3>() = Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m::MotionLimits lim{m::Limit::norm(0.1), m::Limit::norm(10), m::Limit::norm(100),
                      m::Limit::norm(1.0), m::Limit::norm(10), m::Limit::norm(100)};
  const m::Motion origin(H_B, H_E, lim);
  lim.point = Eigen::Vector3d(0.5, 0.0, 0.0);
  const m::Motion tip(H_B, H_E, lim);
  EXPECT_DOUBLE_EQ(origin.profile_limits().velocity, 1.0);
  EXPECT_NEAR(tip.profile_limits().velocity, 0.2, 1e-12);  // 0.1 m/s / 0.5 m
  EXPECT_GT(tip.duration(), origin.duration());
  double v_max = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    v_max = std::max(v_max, point_state(tip.sample(tip.duration() * i / 1000.0), lim.point).v.norm());
  }
  EXPECT_NEAR(v_max, 0.1, 1e-9);
}

TEST(ReplanProperty, OffPathStateIsRefusedNamingTheArgument) {
  Eigen::Matrix4d H_B = Eigen::Matrix4d::Identity(), H_E = Eigen::Matrix4d::Identity();
  H_E(0, 3) = 1.0;
  const m::MotionLimits lim{m::Limit::norm(1), m::Limit::norm(1), m::Limit::norm(1),
                            m::Limit::norm(1), m::Limit::norm(1), m::Limit::norm(1)};
  g::Vector6d twist = g::Vector6d::Zero(), acc = g::Vector6d::Zero();
  twist[4] = 0.5;  // moving along y, goal along x
  try {
    m::Motion::from_state(H_B, H_E, lim, twist, acc);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("twist:", 0), 0u) << e.what();
  }
  twist.setZero();
  twist[3] = 0.5;
  acc[4] = 0.1;
  try {
    m::Motion::from_state(H_B, H_E, lim, twist, acc);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("acceleration:", 0), 0u) << e.what();
  }
  acc.setZero();
  acc[3] = NAN;
  EXPECT_THROW(m::Motion::from_state(H_B, H_E, lim, twist, acc), std::invalid_argument);
  // Along the path it plans, continuously.
  acc.setZero();
  const m::Motion ok = m::Motion::from_state(H_B, H_E, lim, twist, acc);
  EXPECT_FALSE(ok.starts_at_rest());
  EXPECT_NEAR(ok.sample(0.0).twist[3], 0.5, 1e-15);
  EXPECT_NEAR(ok.pose(ok.duration())(0, 3), 1.0, 1e-12);
}
