// Over 400 lines on purpose: the velocity, acceleration and jerk caps of a screw (eq. 4.69-4.86,
// with the centripetal terms) and the searches that combine them form one derivation.
#include "motion/profile_limits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "motion/jerk_profile.hpp"
#include "motion/soft_motion_profile.hpp"

namespace posemotion::motion {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Golden-section iterations of the screw search (interval shrinks by 0.618 each): the
// result is always feasible; these only set how close to the best duration it gets
// (0.618^12 ~ 3e-3 of the search interval, near the optimum ~1e-5 of the duration).
constexpr int kOuterIterations = 12;
// A greedy screw choice within this relative margin of the duration lower bound is kept.
constexpr double kGreedyTolerance = 1e-4;
constexpr int kInnerIterations = 12;
// The fast search (fast_search): Brent's method per level, to this fraction of the
// bracket (the duration error is quadratic in it near the minimum) or this many steps.
constexpr double kFastTolerance = 1e-3;
constexpr int kFastMaxEvaluations = 12;
// Warm-started inner searches (V within w V_best of the best V so far): bracket
// [A / (1 + w), A (1 + w)] around the best A so far, searched to this fraction of its width.
constexpr double kWarmWidth = 0.05;
constexpr double kWarmTolerance = 1e-2;

// Largest x >= 0 with P sqrt(x^2 + c2) + Q x <= a (P, Q >= 0, a > 0); -1 if even x = 0
// violates it. From (Q^2 - P^2) x^2 - 2 a Q x + a^2 - P^2 c2 = 0, rationalised.
double solve_hyperbolic(double P, double Q, double a, double c2) {
  if (P == 0.0) return Q == 0.0 ? kInf : a / Q;
  const double num = a * a - P * P * c2;
  if (num < 0.0) return -1.0;
  if (num == 0.0) return 0.0;  // on the boundary (and 0/0 below otherwise)
  const double disc = std::max(0.0, a * a + (Q * Q - P * P) * c2);
  const double den = a * Q + P * std::sqrt(disc);
  return den > 0.0 ? num / den : 0.0;
}

// The helix geometry entering the bounds, per world axis.
struct Helix {
  double rho, lambda, L;
  Eigen::Vector3d P, Q;  // P_i = rho s_i, Q_i = |lambda n_i|
};

Helix make_helix(const ScrewParameters& s) {
  Helix h;
  h.rho = s.r.norm();
  h.lambda = s.pitch;
  h.L = std::hypot(h.rho, h.lambda);
  for (int i = 0; i < 3; ++i) {
    const double ni = s.axis[i];
    // s_i = sqrt(1 - n_i^2) computed from the other two components: 1 - n_i^2 cancels
    // when n is nearly axis i, and s_i then decides the in-plane bound.
    const double nj = s.axis[(i + 1) % 3], nk = s.axis[(i + 2) % 3];
    h.P[i] = h.rho * std::hypot(nj, nk);
    h.Q[i] = std::abs(h.lambda * ni);
  }
  return h;
}

// Largest V allowed by the linear velocity limit.
double velocity_cap(const Helix& h, const Limit& lim) {
  if (!lim.per_axis) return h.L > 0.0 ? lim.value.x() / h.L : kInf;
  double cap = kInf;
  for (int i = 0; i < 3; ++i) {
    const double k = h.P[i] + h.Q[i];
    if (k > 0.0) cap = std::min(cap, lim.value[i] / k);
  }
  return cap;
}

// Supremum of V for which some A > 0 and J > 0 are feasible (centripetal terms alone).
double centripetal_velocity_cap(const Helix& h, const Limit& acc, const Limit& jerk) {
  double cap = kInf;
  for (int i = 0; i < (acc.per_axis ? 3 : 1); ++i) {
    const double P = acc.per_axis ? h.P[i] : h.rho;
    if (P > 0.0) cap = std::min(cap, std::sqrt(acc.value[i] / P));
  }
  for (int i = 0; i < (jerk.per_axis ? 3 : 1); ++i) {
    const double P = jerk.per_axis ? h.P[i] : h.rho;
    if (P > 0.0) cap = std::min(cap, std::cbrt(jerk.value[i] / P));
  }
  return cap;
}

// Largest A allowed by the linear acceleration limit at velocity bound V (-1: none).
double acceleration_cap(const Helix& h, const Limit& lim, double V) {
  const double V4 = V * V * V * V;
  if (!lim.per_axis) {
    const double a = lim.value.x();
    const double num = a * a - V4 * h.rho * h.rho;
    if (num < 0.0) return -1.0;
    return h.L > 0.0 ? std::sqrt(num) / h.L : kInf;
  }
  double cap = kInf;
  for (int i = 0; i < 3; ++i) cap = std::min(cap, solve_hyperbolic(h.P[i], h.Q[i], lim.value[i], V4));
  return cap;
}

// Supremum of A for which some J > 0 is feasible at velocity bound V.
double acceleration_cap_from_jerk(const Helix& h, const Limit& lim, double V) {
  const double V6 = V * V * V * V * V * V;
  double cap = kInf;
  for (int i = 0; i < (lim.per_axis ? 3 : 1); ++i) {
    const double P = lim.per_axis ? h.P[i] : h.rho;
    if (P == 0.0) continue;
    const double x = lim.value[i] * lim.value[i] / (P * P) - V6;
    cap = std::min(cap, x > 0.0 ? std::sqrt(x) / (3.0 * V) : -1.0);
  }
  return cap;
}

// Largest J allowed by the linear jerk limit at bounds V, A (-1: none).
double jerk_cap(const Helix& h, const Limit& lim, double V, double A) {
  const double V3 = V * V * V;
  const double K2 = 9.0 * V * V * A * A;
  if (!lim.per_axis) {
    // rho^2 (J + V^3)^2 + lambda^2 J^2 + rho^2 K2 <= j^2, a quadratic in J.
    const double j = lim.value.x();
    const double r2 = h.rho * h.rho, L2 = h.L * h.L;
    if (L2 == 0.0) return kInf;
    const double num = j * j - r2 * (V3 * V3 + K2);
    if (num < 0.0) return -1.0;
    const double disc = r2 * r2 * V3 * V3 + L2 * num;
    return num / (r2 * V3 + std::sqrt(disc));
  }
  double cap = kInf;
  for (int i = 0; i < 3; ++i) {
    // P sqrt(u^2 + K2) + Q u <= j + Q V^3 with u = J + V^3.
    const double P = h.P[i], Q = h.Q[i], j = lim.value[i];
    if (P == 0.0) {  // axial component only: Q J <= j
      if (Q > 0.0) cap = std::min(cap, j / Q);
      continue;
    }
    const double u = solve_hyperbolic(P, Q, j + Q * V3, K2);
    if (!(u >= V3)) {
      cap = -1.0;
      break;
    }
    // u - V^3 cancels when V^3 >> J (tiny rho) and may land on the infeasible side by
    // rounding: check g(J) = P sqrt((J + V^3)^2 + K2) + Q J - j <= 0 directly and, if it
    // fails, bisect on [0, J] (g is increasing) for the largest feasible J.
    auto g = [&](double x) { return P * std::sqrt((x + V3) * (x + V3) + K2) + Q * x - j; };
    double J = u - V3;
    double gJ = g(J);
    if (gJ > 0.0) {
      // One Newton step from the infeasible side with a rounding margin usually suffices.
      const double s = std::sqrt((J + V3) * (J + V3) + K2);
      const double dg = P * (J + V3) / s + Q;
      if (dg > 0.0) {
        const double J1 = J - (gJ + 4e-16 * j) / dg;
        if (J1 >= 0.0 && g(J1) <= 0.0) {
          cap = std::min(cap, J1);
          continue;
        }
      }
      double lo = 0.0, hi = J;
      if (g(lo) > 0.0) {
        cap = -1.0;
        break;
      }
      for (int it = 0; it < 64 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (g(mid) <= 0.0 ? lo : hi) = mid;
      }
      J = lo;
    }
    cap = std::min(cap, J);
  }
  return cap;
}

struct Caps {
  double V, A, J;  // angular limits along the axis
};

// Golden-section minimisation of f on [lo, hi]; also tries hi itself (the limits are
// often binding there) and returns the best argument found.
template <class F>
double golden_minimise(F f, double lo, double hi, int iterations) {
  constexpr double g = 0.6180339887498949;
  double best_x = hi, best_f = f(hi);
  double a = lo, b = hi;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = f(x1), f2 = f(x2);
  for (int k = 0; k < iterations; ++k) {
    if (f1 <= f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = f(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = f(x2);
    }
  }
  if (f1 < best_f) {
    best_f = f1;
    best_x = x1;
  }
  if (f2 < best_f) {
    best_x = x2;
  }
  return best_x;
}

// What the screw searches share: the helix, the limits, the angular caps and the angle.
struct SearchContext {
  const Helix& h;
  const MotionLimits& limits;
  Caps caps;
  double theta;

  // Largest A worth trying at velocity bound V (-1 or 0: none).
  double A_hi(double V) const {
    return std::min({caps.A, acceleration_cap(h, limits.linear_acceleration, V),
                     acceleration_cap_from_jerk(h, limits.linear_jerk, V)});
  }
  // J at its largest feasible value for (V, A); -1 when none.
  double J_of(double V, double A) const { return std::min(caps.J, jerk_cap(h, limits.linear_jerk, V, A)); }
  // Duration with J at its largest feasible value (inf when infeasible).
  double T_of(double V, double A) const {
    if (!(A > 0.0)) return kInf;
    const double J = J_of(V, A);
    return J > 0.0 ? SoftMotionProfile::duration_of(theta, V, A, J) : kInf;
  }
};

struct Choice {
  double V = 0.0, A = 0.0, J = 0.0, T = kInf;
};

// The first planner's search (kept as the reference of tests and benchmarks): nested
// golden sections, 12 iterations each, over V in (0, V_hi] and A in (0, A_hi(V)].
Choice nested_golden_search(const SearchContext& ctx, double V_hi) {
  auto best_A = [&](double V, double* duration) {
    const double A_hi = ctx.A_hi(V);
    if (!(A_hi > 0.0)) {
      *duration = kInf;
      return 0.0;
    }
    auto T_of_A = [&](double A) { return ctx.T_of(V, A); };
    const double A = golden_minimise(T_of_A, 0.0, A_hi, kInnerIterations);
    *duration = T_of_A(A);
    return A;
  };
  auto T_of_V = [&](double V) {
    if (!(V > 0.0)) return kInf;
    double T;
    best_A(V, &T);
    return T;
  };
  Choice c;
  c.V = golden_minimise(T_of_V, 0.0, V_hi, kOuterIterations);
  c.A = best_A(c.V, &c.T);
  c.J = ctx.J_of(c.V, c.A);
  return c;
}

// Minimisation of a unimodal f on [lo, hi] in few evaluations. When the minimum may be at
// hi (a limit binding: try_hi), hi and a point just below it are tried first; otherwise,
// or when f still decreases below hi, Brent's method (parabolic steps through the three
// best points, golden-section steps when those do not shrink the bracket: R. P. Brent,
// Algorithms for Minimization without Derivatives, 1973, ch. 5) runs to an absolute
// tolerance tol_rel (hi - lo) or max_evals evaluations. Returns the best argument
// evaluated and its value in *f_best.
template <class F>
double brent_minimise(F f, double lo, double hi, bool try_hi, double tol_rel, int max_evals, double* f_best) {
  constexpr double c = 0.3819660112501051;  // 2 - golden ratio
  const double tol = tol_rel * (hi - lo);
  double a = lo, b = hi, x, w, v, fx, fw, fv;
  if (try_hi) {
    const double near = hi - tol;
    const double f_hi = f(hi), f_near = f(near);
    if (f_hi <= f_near) {
      *f_best = f_hi;
      return hi;
    }
    b = near;
    x = near;
    fx = f_near;
    w = v = hi;
    fw = fv = f_hi;
  } else {
    x = w = v = a + c * (b - a);
    fx = fw = fv = f(x);
  }
  double d = 0.0, e = 0.0;
  for (int it = 0; it < max_evals; ++it) {
    const double m = 0.5 * (a + b);
    if (std::abs(x - m) <= 2.0 * tol - 0.5 * (b - a)) break;
    bool golden = true;
    if (std::abs(e) > tol) {
      // Vertex of the parabola through (v, fv), (w, fw), (x, fx) as x + p / q; NaN (from
      // infinite values) fails every test below and falls back to golden section.
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      else q = -q;
      if (std::abs(p) < std::abs(0.5 * q * e) && p > q * (a - x) && p < q * (b - x)) {
        e = d;
        d = p / q;
        golden = false;
        const double u = x + d;
        if (u - a < 2.0 * tol || b - u < 2.0 * tol) d = x < m ? tol : -tol;
      }
    }
    if (golden) {
      e = (x < m ? b : a) - x;
      d = c * e;
    }
    const double u = std::abs(d) >= tol ? x + d : x + (d > 0.0 ? tol : -tol);
    const double fu = f(u);
    if (fu <= fx) {
      (u < x ? b : a) = x;
      v = w;
      fv = fw;
      w = x;
      fw = fx;
      x = u;
      fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (fu <= fw || w == x) {
        v = w;
        fv = fw;
        w = u;
        fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u;
        fv = fu;
      }
    }
  }
  *f_best = fx;
  return x;
}

// Peak velocity and acceleration a profile with bounds (V, A, J) reaches over D: a
// profile is unchanged when its bounds are lowered to what it reaches, and the duration
// only grows when the bounds are lowered, so the optimum reaches its bounds and lies
// below the lower-bound profile's peaks (rest to rest, eq. 4.57-4.68).
void reached_peaks(double D, double V, double A, double J, double* v_peak, double* a_peak) {
  A = std::min(A, std::sqrt(J * V));
  if (D >= V * V / A + A * V / J) {
    *v_peak = V;
    *a_peak = A;
    return;
  }
  if (D >= 2.0 * A * A * A / (J * J)) {
    // Trapezoidal acceleration without cruise: v_peak = A (t_a + t_j).
    const double t_j = A / J;
    const double t_a = std::sqrt(0.25 * t_j * t_j + D / A) - 1.5 * t_j;
    *v_peak = A * (std::max(0.0, t_a) + t_j);
    *a_peak = A;
    return;
  }
  const double t_j = std::cbrt(D / (2.0 * J));
  *v_peak = J * t_j * t_j;
  *a_peak = J * t_j;
}

// The fast search: the same nested minimisation over V and A, but on brackets cut down to
// the lower-bound profile's peaks (see reached_peaks) and by Brent's method per level. Every candidate is feasible by
// construction (J from jerk_cap), so the iteration counts only trade duration for planning time.
Choice fast_search(const SearchContext& ctx, double V_hi, double V_top, double A_lb, double J_lb) {
  double v_peak, a_peak;
  reached_peaks(ctx.theta, V_top, A_lb, J_lb, &v_peak, &a_peak);
  V_hi = std::min(V_hi, v_peak * (1.0 + 1e-12));
  const double A_cap = a_peak * (1.0 + 1e-12);
  Choice best;  // best (V, A) evaluated so far; its A warm-starts the next inner search
  auto best_A = [&](double V, double* duration) {
    // A above sqrt(J V) is clamped by the profile (eq. 4.68): not worth trying.
    const double A_jerk = acceleration_cap_from_jerk(ctx.h, ctx.limits.linear_jerk, V);
    const double A_other = std::min({ctx.caps.A, acceleration_cap(ctx.h, ctx.limits.linear_acceleration, V), A_cap,
                                     std::sqrt(J_lb * V) * (1.0 + 1e-12)});
    const double A_hi = std::min(A_jerk, A_other);
    if (!(A_hi > 0.0)) {
      *duration = kInf;
      return 0.0;
    }
    auto T_of_A = [&](double A) { return ctx.T_of(V, A); };
    // At A_jerk the largest feasible J is 0 (infinite duration): hi is then not worth trying.
    const bool try_hi = A_other < A_jerk;
    if (best.A > 0.0 && std::abs(V - best.V) < kWarmWidth * best.V) {
      // The minimiser moves little between nearby V: search around the best A so far, and
      // search the whole bracket only when the answer lands on the narrow bracket's edge.
      const double lo = best.A / (1.0 + kWarmWidth), hi = std::min(A_hi, best.A * (1.0 + kWarmWidth));
      if (lo < hi) {
        double T;
        const double A = brent_minimise(T_of_A, lo, hi, try_hi && hi == A_hi, kWarmTolerance, kFastMaxEvaluations, &T);
        const double edge = 2.0 * kWarmTolerance * (hi - lo);
        if (A > lo + edge && (hi == A_hi || A < hi - edge)) {
          *duration = T;
          return A;
        }
      }
    }
    return brent_minimise(T_of_A, 0.0, A_hi, try_hi, kFastTolerance, kFastMaxEvaluations, duration);
  };
  auto T_of_V = [&](double V) {
    if (!(V > 0.0)) return kInf;
    double T;
    const double A = best_A(V, &T);
    if (T < best.T) best = {V, A, 0.0, T};
    return T;
  };
  double T_V;
  brent_minimise(T_of_V, 0.0, V_hi, true, kFastTolerance, kFastMaxEvaluations, &T_V);
  if (best.A > 0.0) best.J = ctx.J_of(best.V, best.A);
  return best;
}

}  // namespace

double helix_limit_ratio(const ScrewParameters& screw, const MotionLimits& limits, double V, double A, double J,
                         int* which) {
  const Helix h = make_helix(screw);
  const Limit& lv = limits.linear_velocity;
  const Limit& la = limits.linear_acceleration;
  const Limit& lj = limits.linear_jerk;
  const double V2 = V * V, V3 = V2 * V;
  const double in_plane_a = std::sqrt(A * A + V2 * V2);
  const double in_plane_j = std::sqrt((J + V3) * (J + V3) + 9.0 * V2 * A * A);
  double worst = 0.0;
  auto take = [&](double ratio, int id) {
    if (ratio > worst) {
      worst = ratio;
      if (which) *which = id;
    }
  };
  if (!lv.per_axis) take(V * h.L / lv.value.x(), 0);
  if (!la.per_axis) take(std::hypot(A * h.L, V2 * h.rho) / la.value.x(), 1);
  if (!lj.per_axis) take(std::hypot(h.rho * in_plane_j, h.lambda * J) / lj.value.x(), 2);
  for (int i = 0; i < 3; ++i) {
    if (lv.per_axis) take(V * (h.P[i] + h.Q[i]) / lv.value[i], 3 + i);
    if (la.per_axis) take((h.P[i] * in_plane_a + h.Q[i] * A) / la.value[i], 6 + i);
    if (lj.per_axis) take((h.P[i] * in_plane_j + h.Q[i] * J) / lj.value[i], 9 + i);
  }
  return worst;
}

bool helix_within_limits(const ScrewParameters& screw, const MotionLimits& limits, double V, double A, double J,
                         double rel) {
  return helix_limit_ratio(screw, limits, V, A, J, nullptr) <= 1.0 + rel;
}

ProfileLimits choose_profile_limits(const PathGeometry& path, const MotionLimits& limits, ScrewSearch method) {
  ProfileLimits out;
  if (path.kind == MotionKind::None) return out;
  if (path.kind == MotionKind::Linear) {
    out.velocity = limits.linear_velocity.along(path.direction);
    out.acceleration = limits.linear_acceleration.along(path.direction);
    out.jerk = limits.linear_jerk.along(path.direction);
    return out;
  }
  const Eigen::Vector3d& n = path.screw.axis;
  const Caps caps{limits.angular_velocity.along(n), limits.angular_acceleration.along(n), limits.angular_jerk.along(n)};
  out.velocity = caps.V;
  out.acceleration = caps.A;
  out.jerk = caps.J;
  if (path.kind == MotionKind::Rotation) return out;

  const Helix h = make_helix(path.screw);
  const double theta = path.screw.angle;
  const double V_top = std::min(caps.V, velocity_cap(h, limits.linear_velocity));
  // Lower bound on the duration: drop the centripetal terms (V = 0 in the acceleration
  // and jerk bounds). The feasible set lies inside {V <= V_top, A <= A_lb, J <= J_lb} and
  // the duration does not increase with any limit, so no feasible choice is faster.
  const double A_lb = std::min(caps.A, acceleration_cap(h, limits.linear_acceleration, 0.0));
  const double J_lb = std::min(caps.J, jerk_cap(h, limits.linear_jerk, 0.0, 0.0));
  out.duration_lower_bound = SoftMotionProfile::duration_of(theta, V_top, A_lb, J_lb);
  // Greedy candidate: the largest V, then the largest A at V, then the largest J at (V, A).
  // Accepted when within kGreedyTolerance of the lower bound (always when the centripetal
  // terms are negligible); otherwise the search below runs and the better one is kept.
  double best_T = kInf;
  {
    const double A = std::min(caps.A, acceleration_cap(h, limits.linear_acceleration, V_top));
    const double J = A > 0.0 ? std::min(caps.J, jerk_cap(h, limits.linear_jerk, V_top, A)) : -1.0;
    if (A > 0.0 && J > 0.0) {
      out.velocity = V_top;
      out.acceleration = A;
      out.jerk = J;
      best_T = SoftMotionProfile::duration_of(theta, V_top, A, J);
      if (best_T <= out.duration_lower_bound * (1.0 + kGreedyTolerance)) return out;
    }
  }
  out.searched = true;
  const SearchContext ctx{h, limits, caps, theta};
  const double V_hi = std::min(V_top, centripetal_velocity_cap(h, limits.linear_acceleration, limits.linear_jerk));
  const Choice c =
      method == ScrewSearch::NestedGolden ? nested_golden_search(ctx, V_hi) : fast_search(ctx, V_hi, V_top, A_lb, J_lb);
  if (c.T < best_T) {
    out.velocity = c.V;
    out.acceleration = c.A;
    out.jerk = c.J;
  }
  return out;
}

ProfileLimits choose_profile_limits_for_state(const PathGeometry& path, const MotionLimits& limits, double v0,
                                              double a0, double target, const ProfileLimits* hint) {
  constexpr double kSafeSlack = 1e-12;
  // The state may need V a little above V_top where it was planned on the same helix
  // computed from other poses (rounding, 1e-15): such a state counts as safe at V_top.
  constexpr double kHelixSlack = 1e-10;
  // The rest-to-rest choice for the distance to the target (for a zero distance, where any
  // choice is as fast and the search has nothing to minimise, for 1 rad).
  PathGeometry sized = path;
  sized.screw.angle = target != 0.0 ? std::abs(target) : 1.0;
  sized.length = sized.screw.angle;
  const ProfileLimits rest = choose_profile_limits(sized, limits);
  if (path.kind != MotionKind::Screw) return rest;  // the whole feasible box
  const Eigen::Vector3d& n = path.screw.axis;
  const Caps caps{limits.angular_velocity.along(n), limits.angular_acceleration.along(n), limits.angular_jerk.along(n)};
  // A choice is kept when it is feasible on the helix (for a zero distance the rest-to-rest
  // search has nothing to minimise and may return the bare angular caps) and the state is
  // safe under it; the fastest plan wins.
  auto feasible = [&](double V, double A, double J) {
    return V > 0.0 && A > 0.0 && J > 0.0 && V <= caps.V * (1.0 + kSafeSlack) && A <= caps.A * (1.0 + kSafeSlack) &&
           J <= caps.J * (1.0 + kSafeSlack) && helix_within_limits(path.screw, limits, V, A, J, kSafeSlack);
  };
  ProfileLimits out = rest;
  double best = kInf;
  auto consider = [&](double V, double A, double J, double slack) {
    if (!feasible(V, A, J) || !state_is_safe(v0, a0, {V, A, J}, slack)) return false;
    const double T = plan_to_rest(0.0, v0, a0, target, {V, A, J}).duration();
    if (T < best) {
      best = T;
      out.velocity = V;
      out.acceleration = A;
      out.jerk = J;
    }
    return true;
  };
  if (consider(rest.velocity, rest.acceleration, rest.jerk, kSafeSlack)) return out;
  out.searched = true;
  // Bounds the state was planned under are safe for it; the grid below may find faster ones.
  if (hint) consider(hint->velocity, hint->acceleration, hint->jerk, kSafeSlack);
  const Helix h = make_helix(path.screw);
  const SearchContext ctx{h, limits, caps, std::abs(target)};
  const double V_top = std::min({caps.V, velocity_cap(h, limits.linear_velocity),
                                 centripetal_velocity_cap(h, limits.linear_acceleration, limits.linear_jerk)});
  const double v_min = std::min(std::abs(v0), V_top), a_min = std::abs(a0);
  if (!(V_top >= std::abs(v0) * (1.0 - kHelixSlack))) return out;
  // The feasible set is closed downwards in each bound (every helix bound grows with V, A
  // and J), so the grid runs from the state's own needs up to the largest values.
  // V on an even grid first. The window of safe V can be narrow: from |v_stop| up to V_A,
  // where the centripetal terms leave no acceleration bound above |a0| (a state planned at
  // both its velocity and acceleration bound sits at its top). When the even grid finds
  // nothing, V_A is found by bisection (the acceleration cap falls with V) and V is tried on a
  // geometric grid up to it.
  constexpr int kV = 8, kA = 4, kVGeometric = 40;
  const double V_hi = std::max(v_min, V_top * (1.0 - 1e-12));
  auto try_V = [&](double V) {
    if (!(V > 0.0)) return;
    const double A_top = ctx.A_hi(V);
    if (!(A_top >= a_min * (1.0 - kHelixSlack))) return;
    const double A_hi = std::max(std::min(a_min, A_top), A_top * (1.0 - 1e-12));
    for (int k = a_min > 0.0 ? 0 : 1; k <= kA; ++k) {
      const double A = a_min + (A_hi - a_min) * k / kA;
      consider(V, A, ctx.J_of(V, A), kHelixSlack);
    }
  };
  for (int i = 0; i <= kV; ++i) try_V(v_min + (V_hi - v_min) * i / kV);
  if (best < kInf) return out;
  double lo = v_min, hi = V_hi;
  if (!(ctx.A_hi(lo) >= a_min * (1.0 - kHelixSlack))) return out;
  if (ctx.A_hi(hi) >= a_min * (1.0 - kHelixSlack)) lo = hi;
  for (int it = 0; it < 100 && hi - lo > 1e-16 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ctx.A_hi(mid) >= a_min * (1.0 - kHelixSlack) ? lo : hi) = mid;
  }
  const double V_A = lo;
  for (int k = 0; k <= kVGeometric; ++k) try_V(V_A - (V_A - v_min) * std::ldexp(1.0, -k));
  try_V(V_A);
  return out;
}

}  // namespace posemotion::motion
