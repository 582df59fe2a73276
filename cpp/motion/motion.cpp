#include "motion/motion.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "geometry/rigid.hpp"

namespace posemotion::motion {

namespace {
double path_distance(const PathGeometry& path) {
  if (path.kind == MotionKind::Linear) return path.length;
  if (path.kind == MotionKind::Rotation || path.kind == MotionKind::Screw) return path.screw.angle;
  return 0.0;
}

// The path of the point H_path [p_tool; 1]: a linear motion moves every point alike; a
// rotation or screw moves it on a helix about the same axis with the same pitch, whose radius
// vector r is the perpendicular from the point to the axis (a point off the axis of a pure
// rotation therefore moves on a circle: a screw of pitch 0).
PathGeometry point_path(const PathGeometry& path, const Eigen::Matrix4d& H_path, const Eigen::Vector3d& p_tool) {
  PathGeometry g = path;
  // The origin: the path's own r, exactly as classify_path computed it.
  if ((path.kind != MotionKind::Rotation && path.kind != MotionKind::Screw) || p_tool.isZero(0.0)) return g;
  const Eigen::Vector3d p = H_path.topRightCorner<3, 1>() + H_path.topLeftCorner<3, 3>() * p_tool;
  const Eigen::Vector3d& n = path.screw.axis;
  const Eigen::Vector3d to_axis = path.screw.axis_point - p;
  g.screw.r = to_axis - to_axis.dot(n) * n;
  g.screw.r90 = n.cross(g.screw.r);
  if (path.kind == MotionKind::Rotation && g.screw.r.norm() > 0.0) g.kind = MotionKind::Screw;
  return g;
}

void require_feasible(const ProfileLimits& p) {
  if (!(p.velocity > 0.0 && p.acceleration > 0.0 && p.jerk > 0.0 && std::isfinite(p.velocity) &&
        std::isfinite(p.acceleration) && std::isfinite(p.jerk))) {
    throw std::logic_error("Motion: internal error, no feasible profile limits");
  }
}

void require_finite(const geometry::Vector6d& x, const char* name) {
  if (!x.allFinite()) throw std::invalid_argument(std::string(name) + ": must be 6 finite values");
}
}  // namespace

Motion::Motion(const Eigen::Matrix4d& H_start, const Eigen::Matrix4d& H_end, const MotionLimits& limits)
    : H_B_(geometry::validate_rigid(H_start, "H_start")),
      H_E_(geometry::validate_rigid(H_end, "H_end")),
      H_path_(H_B_),
      limits_(limits) {
  limits.validate();
  path_ = classify_path(H_B_, H_E_);
  limited_path_ = point_path(path_, H_path_, limits.point);
  profile_limits_ = choose_profile_limits(limited_path_, limits);
  if (path_.kind != MotionKind::None) {
    require_feasible(profile_limits_);
    const ProfileLimits& p = profile_limits_;
    profile_ = SoftMotionProfile(path_distance(path_), p.velocity, p.acceleration, p.jerk);
  }
  precompute();
}

void Motion::precompute() {
  const Eigen::Matrix3d K = geometry::skew(path_.screw.axis);
  const Eigen::Matrix3d R_B = H_path_.topLeftCorner<3, 3>();
  KR_ = K * R_B;
  K2R_ = K * KR_;
}

ProfileState Motion::coordinate_state(double t) const {
  return moving_ ? jerk_profile_.evaluate(t) : profile_.evaluate(t);
}

Motion Motion::on_path(double q, double v, double a, const ProfileLimits& pl, bool stop, double target) const {
  Motion m;
  m.limits_ = limits_;
  m.H_path_ = H_path_;
  m.path_ = path_;
  m.limited_path_ = limited_path_;
  m.profile_limits_ = pl;
  m.KR_ = KR_;
  m.K2R_ = K2R_;
  m.moving_ = true;
  const ProfileBounds b{pl.velocity, pl.acceleration, pl.jerk};
  // The target coordinate comes from poses (metres near |p|): their rounding, about 1e-16
  // |p| m or 1e-16 rad, is the target's own uncertainty.
  const double p_scale = 1.0 + H_path_.topRightCorner<3, 1>().norm();
  const double tol = path_.kind == MotionKind::Linear ? 1e-14 * p_scale : 1e-14;
  m.jerk_profile_ = stop ? plan_stop(q, v, a, b) : plan_to_rest(q, v, a, target, b, tol);
  m.H_B_ = pose_at_coordinate(q);
  m.H_E_ = pose_at_coordinate(m.jerk_profile_.end().position);
  return m;
}

Motion Motion::stop_at(double t) const {
  if (std::isnan(t)) throw std::invalid_argument("t: time is NaN");
  const ProfileState s = coordinate_state(std::clamp(t, 0.0, duration()));
  if (path_.kind == MotionKind::None) return *this;
  return on_path(s.position, s.velocity, s.acceleration, profile_limits_, true, 0.0);
}

bool Motion::coordinate_of(const Eigen::Matrix4d& H, double q_near, double* q) const {
  constexpr double kTol = 1e-9;  // m and rad
  const Eigen::Vector3d d = H.topRightCorner<3, 1>() - H_path_.topRightCorner<3, 1>();
  double c = 0.0;
  switch (path_.kind) {
    case MotionKind::None: return false;
    case MotionKind::Linear: c = d.dot(path_.direction); break;
    case MotionKind::Rotation:
    case MotionKind::Screw: {
      // The rotation about n from the path origin, then the turn (2 pi k) that matches the
      // travel along the axis (screw) or is nearest q_near (rotation: every turn fits).
      const Eigen::Vector3d w = geometry::so3_log(H.topLeftCorner<3, 3>() * H_path_.topLeftCorner<3, 3>().transpose());
      const double phi = w.dot(path_.screw.axis);
      const double two_pi = 2.0 * std::acos(-1.0);
      const double lam = path_.screw.pitch;
      const double want = path_.kind == MotionKind::Screw && std::abs(lam) > 0.0
                              ? d.dot(path_.screw.axis) / lam  // phi + 2 pi k from the axial travel
                              : q_near;
      c = phi + two_pi * std::round((want - phi) / two_pi);
      break;
    }
  }
  const Eigen::Matrix4d P = pose_at_coordinate(c);
  const double ep = (P.topRightCorner<3, 1>() - H.topRightCorner<3, 1>()).norm();
  const double er = geometry::so3_log(P.topLeftCorner<3, 3>() * H.topLeftCorner<3, 3>().transpose()).norm();
  if (!(ep <= kTol && er <= kTol)) return false;
  *q = c;
  return true;
}

Motion Motion::replan(double t, const Eigen::Matrix4d& H_goal_in) const {
  if (std::isnan(t)) throw std::invalid_argument("t: time is NaN");
  const Eigen::Matrix4d H_goal = geometry::validate_rigid(H_goal_in, "H_goal");
  const double tc = std::clamp(t, 0.0, duration());
  const ProfileState q = coordinate_state(tc);
  double q_goal = 0.0;
  // A goal on this path (its own goal exactly, or any pose of the path): stay on the path as
  // it is, without deriving it again from poses (near the goal a screw's axis from the log
  // of a small rotation carries rounding of 1e-16 / angle).
  const bool own_goal = (H_goal - H_E_).cwiseAbs().maxCoeff() == 0.0 && path_.kind != MotionKind::None;
  if (own_goal) q_goal = moving_ ? jerk_profile_.end().position : profile_.distance();
  if (own_goal || coordinate_of(H_goal, q.position, &q_goal)) {
    if (q.velocity == 0.0 && q.acceleration == 0.0 && !moving_ && tc == 0.0) return Motion(H_B_, H_goal, limits_);
    const ProfileLimits pl = choose_profile_limits_for_state(limited_path_, limits_, q.velocity, q.acceleration,
                                                             q_goal - q.position, &profile_limits_);
    require_feasible(pl);
    Motion m = on_path(q.position, q.velocity, q.acceleration, pl, false, q_goal);
    m.H_E_ = H_goal;
    return m;
  }
  const SetPoint s = sample(tc);
  return from_state(s.pose, H_goal, limits_, s.twist, s.acceleration, &profile_limits_);
}

Motion Motion::from_state(const Eigen::Matrix4d& H_now, const Eigen::Matrix4d& H_goal, const MotionLimits& limits,
                          const geometry::Vector6d& twist, const geometry::Vector6d& acceleration) {
  return from_state(H_now, H_goal, limits, twist, acceleration, nullptr);
}

Motion Motion::from_state(const Eigen::Matrix4d& H_now, const Eigen::Matrix4d& H_goal, const MotionLimits& limits,
                          const geometry::Vector6d& twist, const geometry::Vector6d& acceleration,
                          const ProfileLimits* hint) {
  require_finite(twist, "twist");
  require_finite(acceleration, "acceleration");
  if (twist.isZero(0.0) && acceleration.isZero(0.0)) return Motion(H_now, H_goal, limits);
  Motion rest(H_now, H_goal, limits);  // validates; the path from H_now to H_goal
  PathGeometry path = rest.path_;
  double target = path_distance(path);
  if (path.kind == MotionKind::None) {
    // The goal is the current pose: the path is the screw of the motion itself.
    const geometry::Vector6d& dir = twist.isZero(0.0) ? acceleration : twist;
    Eigen::Matrix4d H_far = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d w = dir.head<3>(), p = rest.H_B_.topRightCorner<3, 1>();
    geometry::Vector6d xi;
    xi << w, dir.tail<3>() - w.cross(p);  // spatial twist: velocity of the point at the world origin
    const double scale = w.norm() > 0.0 ? w.norm() : dir.tail<3>().norm();
    H_far = geometry::se3_exp(xi / scale) * rest.H_B_;
    path = classify_path(rest.H_B_, geometry::validate_rigid(H_far, "H_goal"));
    target = 0.0;
  }
  // Start kinematics of the path at coordinate 0 (fill() at phi = 0): twist = q' T and
  // acceleration = q'' T + q'^2 C with T = [n; n x e + lambda n], C = [0; -e], e = -r
  // (screw), T = [n; 0], C = 0 (rotation about the origin), T = [0; u], C = 0 (linear).
  geometry::Vector6d T = geometry::Vector6d::Zero(), C = geometry::Vector6d::Zero();
  if (path.kind == MotionKind::Linear) {
    T.tail<3>() = path.direction;
  } else {
    const ScrewParameters& sp = path.screw;
    T.head<3>() = sp.axis;
    if (path.kind == MotionKind::Screw) {
      T.tail<3>() = -sp.r90 + sp.pitch * sp.axis;
      C.tail<3>() = sp.r;
    }
  }
  const double q1 = twist.dot(T) / T.squaredNorm();
  const double q2 = (acceleration - q1 * q1 * C).dot(T) / T.squaredNorm();
  // Relative residual allowed, and a floor for states whose values are rounding (a zero
  // acceleration recomputed from other poses).
  constexpr double kRel = 1e-9;
  const double kAbs = 1e-13 * (1.0 + twist.norm() + acceleration.norm());
  const double r1 = (twist - q1 * T).norm(), r2 = (acceleration - q2 * T - q1 * q1 * C).norm();
  if (!(r1 <= kRel * twist.norm() + kAbs)) {
    std::ostringstream msg;
    msg << "twist: the moving state does not move along the " << to_string(path.kind)
        << " path from H_now to H_goal (residual " << r1 << " of " << twist.norm()
        << "); stop first (Motion.stop_at) or choose a goal on the current path";
    throw std::invalid_argument(msg.str());
  }
  if (!(r2 <= kRel * (acceleration.norm() + q1 * q1 * C.norm()) + kAbs)) {
    std::ostringstream msg;
    msg << "acceleration: the moving state does not move along the " << to_string(path.kind)
        << " path from H_now to H_goal (residual " << r2 << " of " << acceleration.norm() << ")";
    throw std::invalid_argument(msg.str());
  }
  Motion base = rest;
  base.path_ = path;
  base.limited_path_ = point_path(path, base.H_path_, limits.point);
  base.precompute();
  const ProfileLimits pl = choose_profile_limits_for_state(base.limited_path_, limits, q1, q2, target, hint);
  require_feasible(pl);
  return base.on_path(0.0, q1, q2, pl, false, target);
}

namespace {
// sin q, cos q and 1 - cos q (without cancellation for small q), computed once per sample.
struct Trig {
  double s, c, omc;
  explicit Trig(double q) : s(std::sin(q)), c(std::cos(q)), omc(c > 0.0 ? s * s / (1.0 + c) : 1.0 - c) {}
};
}  // namespace

Eigen::Matrix4d Motion::pose_at_coordinate(double q) const {
  Eigen::Matrix4d H = H_path_;
  switch (path_.kind) {
    case MotionKind::None: break;
    case MotionKind::Linear: H.topRightCorner<3, 1>() += q * path_.direction; break;
    case MotionKind::Rotation:
    case MotionKind::Screw: {
      const Trig tr(q);
      H.topLeftCorner<3, 3>() += tr.s * KR_ + tr.omc * K2R_;  // Rot(n, q) R_B (Rodrigues)
      const ScrewParameters& sp = path_.screw;
      H.topRightCorner<3, 1>() += tr.omc * sp.r - tr.s * sp.r90 + (q * sp.pitch) * sp.axis;
      break;
    }
  }
  return H;
}

void Motion::fill(const ProfileState& st, SetPoint* out, bool derivatives) const {
  const double q1 = st.velocity, q2 = st.acceleration, q3 = st.jerk;
  switch (path_.kind) {
    case MotionKind::None:
      out->pose = H_path_;
      if (!derivatives) return;
      out->twist.setZero();
      out->acceleration.setZero();
      out->jerk.setZero();
      return;
    case MotionKind::Linear: {
      out->pose = H_path_;
      const Eigen::Vector3d& u = path_.direction;
      out->pose.topRightCorner<3, 1>() += st.position * u;
      if (!derivatives) return;
      out->twist << Eigen::Vector3d::Zero(), q1 * u;
      out->acceleration << Eigen::Vector3d::Zero(), q2 * u;
      out->jerk << Eigen::Vector3d::Zero(), q3 * u;
      return;
    }
    case MotionKind::Rotation:
    case MotionKind::Screw: {
      const ScrewParameters& sp = path_.screw;
      const Eigen::Vector3d& n = sp.axis;
      const Trig tr(st.position);
      out->pose = H_path_;
      out->pose.topLeftCorner<3, 3>() += tr.s * KR_ + tr.omc * K2R_;  // Rot(n, phi) R_B
      out->pose.topRightCorner<3, 1>() += tr.omc * sp.r - tr.s * sp.r90 + (st.position * sp.pitch) * n;
      if (!derivatives) return;
      // e = -r(phi) (axis -> set-point), n x e = -r90(phi), r90(phi) = c r90 - s r.
      const Eigen::Vector3d e = -(tr.c * sp.r + tr.s * sp.r90);
      const Eigen::Vector3d nxe = tr.s * sp.r - tr.c * sp.r90;
      const Eigen::Vector3d tangent = nxe + sp.pitch * n;  // dp/dphi
      out->twist << q1 * n, q1 * tangent;
      out->acceleration << q2 * n, q2 * tangent - (q1 * q1) * e;
      out->jerk << q3 * n, (q3 - q1 * q1 * q1) * nxe - (3.0 * q1 * q2) * e + (q3 * sp.pitch) * n;
      return;
    }
  }
}

SetPoint Motion::sample(double t) const {
  SetPoint out;
  fill(coordinate_state(t), &out, true);
  return out;
}

Eigen::Matrix4d Motion::pose(double t) const { return pose_at_coordinate(coordinate_state(t).position); }

}  // namespace posemotion::motion
