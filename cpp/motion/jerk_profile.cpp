#include "motion/jerk_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace posemotion::motion {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Samples of the distance function per piece of v_p when bracketing its roots.
constexpr int kSamplesPerPiece = 12;

ProfileState advance(const ProfileState& s, double t, double j) {
  const double t2 = t * t;
  return {s.position + s.velocity * t + 0.5 * s.acceleration * t2 + j * t2 * t / 6.0,
          s.velocity + s.acceleration * t + 0.5 * j * t2, s.acceleration + j * t, j};
}

void require_finite(double x, const char* name) {
  if (!std::isfinite(x)) {
    std::ostringstream msg;
    msg << name << ": must be finite, got " << x;
    throw std::invalid_argument(msg.str());
  }
}

void require_bounds(const ProfileBounds& b) {
  require_positive_limit(b.velocity, "velocity bound");
  require_positive_limit(b.acceleration, "acceleration bound");
  require_positive_limit(b.jerk, "jerk bound");
}

// Segments of a part of the profile (at most three) and their total duration.
struct Part {
  JerkSegment seg[3];
  int n = 0;
  double duration = 0.0;
  void add(double t, double j, double a_end) {
    seg[n++] = {t, j, a_end};
    duration += t;
  }
};

// Time-optimal change from (v, a), |a| <= A, to (vt, 0). Let v_stop = v + a|a|/(2J), the
// velocity where jerk -sign(a) J brings a to zero. The acceleration must end at zero, so
// every admissible profile first moves the jerk in one direction: s = +1 when vt >= v_stop
// (more velocity than v_stop: raise a first), s = -1 otherwise. Mirroring by s (a' = s a,
// dv = s (vt - v) >= a'|a'|/(2J)), the profile is jerk +J up to a peak a_p, a plateau at
// A if the peak would exceed it, jerk -J down to zero; the velocity gained is
//   dv = (a_p^2 - a'^2)/(2J) + a_p t_2 + a_p^2/(2J),
// so a_p^2 = J dv + a'^2/2 without plateau; with the plateau a_p = A and
// t_2 = (dv - (2A^2 - a'^2)/(2J)) / A. Durations: t_1 = (a_p - a')/J, t_3 = a_p/J. This is
// bang-bang in jerk with at most one switch per side of the acceleration bound, the
// time-optimal structure of a double integrator in (v, a) with bounded input.
Part velocity_change(double v, double a, double vt, double A, double J) {
  const double v_stop = v + a * std::abs(a) / (2.0 * J);
  Part p;
  // vt at v_stop up to rounding: bring a to zero and stop there. Otherwise the rounding
  // (delta = |vt - v_stop|) would add a peak a_p = sqrt(J delta) and 2 a_p / J of time, a
  // square root of the rounding (1e-8 s from 1e-16 m/s).
  if (std::abs(vt - v_stop) <= 1e-13 * (std::abs(v) + std::abs(vt) + a * a / J)) {
    p.add(std::abs(a) / J, a > 0.0 ? -J : J, 0.0);
    return p;
  }
  const double s = vt >= v_stop ? 1.0 : -1.0;
  const double as = s * a, dv = s * (vt - v);
  // a_p >= a' in exact arithmetic; dv = s (vt - v) cancels when vt is near v_stop, and the
  // max keeps the profile continuous there (its velocity is then off by that rounding only).
  double ap = std::max(as, std::sqrt(std::max(0.0, J * dv + 0.5 * as * as)));
  double t2 = 0.0;
  if (ap > A) {
    ap = A;
    t2 = std::max(0.0, (dv - (2.0 * A * A - as * as) / (2.0 * J)) / A);
  }
  p.add(std::max(0.0, (ap - as) / J), s * J, s * ap);
  p.add(t2, 0.0, s * ap);
  p.add(ap / J, -s * J, 0.0);
  return p;
}

ProfileState run_segment(const ProfileState& s, const JerkSegment& seg) {
  ProfileState e = advance(s, seg.duration, seg.jerk);
  if (!std::isnan(seg.end_acceleration)) e.acceleration = seg.end_acceleration;
  return e;
}

ProfileState run(ProfileState s, const Part& p) {
  for (int i = 0; i < p.n; ++i) s = run_segment(s, p.seg[i]);
  return s;
}

// Distance and duration of reach(v_p) + stop(v_p) without cruise, from (0, v, a).
struct Shape {
  Part reach, stop;
  double distance, duration;
};

Shape shape_of(double v, double a, double vp, const ProfileBounds& b) {
  Shape sh;
  sh.reach = velocity_change(v, a, vp, b.acceleration, b.jerk);
  const ProfileState mid = run({0.0, v, a, 0.0}, sh.reach);
  sh.stop = velocity_change(vp, 0.0, 0.0, b.acceleration, b.jerk);
  // The stop from (v_p, 0) is point-symmetric about its midpoint: distance v_p T / 2.
  sh.distance = mid.position + 0.5 * vp * sh.stop.duration;
  sh.duration = sh.reach.duration + sh.stop.duration;
  return sh;
}

// Root of f on [lo, hi] with f(lo), f(hi) of opposite signs, by bisection to the last bit.
template <class F>
double bisect(F f, double lo, double hi, double f_lo) {
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    const double fm = f(mid);
    if (fm == 0.0) return mid;
    if ((fm < 0.0) == (f_lo < 0.0)) {
      lo = mid;
      f_lo = fm;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace

bool state_is_safe(double v, double a, const ProfileBounds& b, double rel) {
  const double V = b.velocity * (1.0 + rel);
  if (std::abs(v) > V || std::abs(a) > b.acceleration * (1.0 + rel)) return false;
  return std::abs(v + a * std::abs(a) / (2.0 * b.jerk)) <= V;
}

JerkProfile::JerkProfile(const ProfileState& start, std::vector<JerkSegment> segments) {
  require_finite(start.position, "p0");
  require_finite(start.velocity, "v0");
  require_finite(start.acceleration, "a0");
  start_ = {start.position, start.velocity, start.acceleration, 0.0};
  segments_.reserve(segments.size());
  for (const JerkSegment& s : segments) {
    if (!(std::isfinite(s.duration) && s.duration >= 0.0 && std::isfinite(s.jerk) && !std::isinf(s.end_acceleration))) {
      throw std::invalid_argument("segments: every duration must be finite and >= 0 and every jerk finite");
    }
    if (s.duration > 0.0) segments_.push_back(s);
  }
  ProfileState s = start_;
  double t = 0.0;
  for (const JerkSegment& seg : segments_) {
    s.jerk = seg.jerk;
    states_.push_back(s);
    s = run_segment(s, seg);
    t += seg.duration;
    times_.push_back(t);
  }
  duration_ = t;
  end_ = {s.position, s.velocity, s.acceleration, 0.0};
}

JerkProfile::JerkProfile(const ProfileState& start, std::vector<JerkSegment> segments, double rest_position)
    : JerkProfile(start, std::move(segments)) {
  require_finite(rest_position, "rest_position");
  end_ = {rest_position, 0.0, 0.0, 0.0};
}

ProfileState JerkProfile::evaluate(double t) const {
  if (std::isnan(t)) throw std::invalid_argument("t: time is NaN");
  if (t <= 0.0 || segments_.empty()) {
    ProfileState s = start_;
    s.jerk = segments_.empty() ? 0.0 : segments_.front().jerk;
    return t <= 0.0 ? s : end_;
  }
  if (t >= duration_) return end_;
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - times_.begin()) - 1;
  return advance(states_[i], t - times_[i], segments_[i].jerk);
}

JerkProfile plan_stop(double p0, double v0, double a0, const ProfileBounds& b) {
  require_finite(p0, "p0");
  require_finite(v0, "v0");
  require_finite(a0, "a0");
  require_bounds(b);
  std::vector<JerkSegment> segs;
  ProfileState s{p0, v0, a0, 0.0};
  if (std::abs(a0) > b.acceleration) {
    // Outside the acceleration bound: the fastest way back is full jerk towards zero.
    const double j = a0 > 0.0 ? -b.jerk : b.jerk;
    const double t = (std::abs(a0) - b.acceleration) / b.jerk;
    segs.push_back({t, j, std::copysign(b.acceleration, a0)});
    s = run_segment(s, segs.back());
  }
  const Part p = velocity_change(s.velocity, s.acceleration, 0.0, b.acceleration, b.jerk);
  for (int i = 0; i < p.n; ++i) segs.push_back(p.seg[i]);
  const JerkProfile raw({p0, v0, a0, 0.0}, segs);
  return JerkProfile({p0, v0, a0, 0.0}, segs, raw.end().position);
}

JerkProfile plan_to_rest(double p0, double v0, double a0, double target, const ProfileBounds& b, double tolerance) {
  require_finite(p0, "p0");
  require_finite(v0, "v0");
  require_finite(a0, "a0");
  require_finite(target, "target");
  require_bounds(b);
  if (!(tolerance >= 0.0 && std::isfinite(tolerance)))
    throw std::invalid_argument("tolerance: must be finite and >= 0");
  const double V = b.velocity, A = b.acceleration, J = b.jerk;
  std::vector<JerkSegment> segs;
  ProfileState s{p0, v0, a0, 0.0};
  if (std::abs(a0) > A) {
    const double j = a0 > 0.0 ? -J : J;
    const double t = (std::abs(a0) - A) / J;
    segs.push_back({t, j, std::copysign(A, a0)});
    s = run_segment(s, segs.back());
  }
  const double v = s.velocity, a = s.acceleration;
  const double delta = target - s.position;
  // Candidates: cruise at +V or -V where the distance allows, and every v_p in (-V, V) whose
  // shape covers exactly delta. The fastest is kept.
  double best_T = kInf, best_vp = 0.0, best_cruise = 0.0;
  auto consider = [&](double vp, double cruise, double T) {
    if (T < best_T) {
      best_T = T;
      best_vp = vp;
      best_cruise = cruise;
    }
  };
  const Shape top = shape_of(v, a, V, b), bottom = shape_of(v, a, -V, b);
  if (top.distance <= delta) consider(V, (delta - top.distance) / V, top.duration + (delta - top.distance) / V);
  if (bottom.distance >= delta)
    consider(-V, (bottom.distance - delta) / V, bottom.duration + (bottom.distance - delta) / V);
  // The distance is smooth in v_p between the points where the reach changes direction
  // (v_stop), a plateau starts in the reach (v +- (2A^2 - a^2)/(2J)) or in the stop
  // (+-A^2/J), and v_p = 0; its roots are bracketed on a grid of each piece and bisected.
  const double plateau = (2.0 * A * A - a * a) / (2.0 * J);
  std::array<double, 8> knots = {-V,         V,  v + a * std::abs(a) / (2.0 * J), v + plateau, v - plateau, A * A / J,
                                 -A * A / J, 0.0};
  for (double& k : knots) k = std::clamp(k, -V, V);
  std::sort(knots.begin(), knots.end());
  // A distance within this of delta counts as a root: the end state is set to the target
  // exactly, so the profile moves by at most this much more than it integrates to. Without
  // it, a root at the end of a piece (the state already on a time-optimal profile to the
  // target, e.g. re-planning a motion to its own goal) may be lost to rounding.
  const double near = tolerance + 1e-13 * (std::abs(delta) + std::abs(v) * std::abs(v) / A + std::abs(v) * A / J +
                                           std::abs(a) * std::abs(a) * std::abs(a) / (J * J) + std::abs(s.position));
  auto f = [&](double vp) {
    const double d = shape_of(v, a, vp, b).distance - delta;
    return std::abs(d) <= near ? 0.0 : d;
  };
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    const double lo = knots[k], hi = knots[k + 1];
    if (!(hi > lo)) continue;
    double x0 = lo, f0 = f(lo);
    for (int i = 1; i <= kSamplesPerPiece; ++i) {
      const double x1 = i == kSamplesPerPiece ? hi : lo + (hi - lo) * i / kSamplesPerPiece;
      const double f1 = f(x1);
      double root = std::numeric_limits<double>::quiet_NaN();
      if (f0 == 0.0) root = x0;
      else if ((f0 < 0.0) != (f1 < 0.0) && f1 != 0.0) root = bisect(f, x0, x1, f0);
      if (!std::isnan(root)) consider(root, 0.0, shape_of(v, a, root, b).duration);
      x0 = x1;
      f0 = f1;
    }
    if (f0 == 0.0) consider(x0, 0.0, shape_of(v, a, x0, b).duration);
  }
  // The second family: a0 moved towards zero for t_1 < |a0|/J without reaching it, then the
  // time-optimal stop. Its acceleration never changes sign, so it has no peak velocity to
  // parametrise: these cover the distances between the shortest stop (t_1 = 0) and the
  // v_p = v_stop member of the first family (t_1 = |a0|/J), moving less sharply at first.
  double best_t1 = -1.0;
  if (a != 0.0) {
    const double j1 = a > 0.0 ? -J : J, t1_max = std::abs(a) / J;
    auto g_shape = [&](double t1) {
      const ProfileState s1 = advance({0.0, v, a, 0.0}, t1, j1);
      const Part stop = velocity_change(s1.velocity, s1.acceleration, 0.0, A, J);
      const ProfileState e = run(s1, stop);
      const double d = e.position - delta;
      return std::make_pair(std::abs(d) <= near ? 0.0 : d, t1 + stop.duration);
    };
    double x0 = 0.0, f0 = g_shape(0.0).first;
    for (int i = 1; i <= 2 * kSamplesPerPiece; ++i) {
      const double x1 = t1_max * i / (2 * kSamplesPerPiece);
      const double f1 = g_shape(x1).first;
      double root = std::numeric_limits<double>::quiet_NaN();
      if (f0 == 0.0) root = x0;
      else if ((f0 < 0.0) != (f1 < 0.0) && f1 != 0.0)
        root = bisect([&](double t) { return g_shape(t).first; }, x0, x1, f0);
      if (!std::isnan(root)) {
        const double T = g_shape(root).second;
        if (T < best_T) {
          best_T = T;
          best_t1 = root;
        }
      }
      x0 = x1;
      f0 = f1;
    }
  }
  if (!std::isfinite(best_T)) {
    // The distance is continuous in v_p with D(-V) <= delta <= D(V) here, so a root exists;
    // reaching this means the bracketing failed.
    std::ostringstream msg;
    msg.precision(17);
    msg << "plan_to_rest: internal error, no profile found from (" << p0 << ", " << v0 << ", " << a0 << ") to "
        << target << " under V=" << V << " A=" << A << " J=" << J;
    throw std::logic_error(msg.str());
  }
  if (best_t1 >= 0.0) {
    const double j1 = a > 0.0 ? -J : J;
    const ProfileState s1 = advance({0.0, v, a, 0.0}, best_t1, j1);
    const Part stop = velocity_change(s1.velocity, s1.acceleration, 0.0, A, J);
    segs.push_back({best_t1, j1});
    for (int i = 0; i < stop.n; ++i) segs.push_back(stop.seg[i]);
    return JerkProfile({p0, v0, a0, 0.0}, segs, target);
  }
  const Shape sh = shape_of(v, a, best_vp, b);
  for (int i = 0; i < sh.reach.n; ++i) segs.push_back(sh.reach.seg[i]);
  segs.push_back({best_cruise, 0.0, 0.0});
  for (int i = 0; i < sh.stop.n; ++i) segs.push_back(sh.stop.seg[i]);
  return JerkProfile({p0, v0, a0, 0.0}, segs, target);
}

}  // namespace posemotion::motion
