#include "motion/motion.hpp"

#include <cmath>
#include <stdexcept>

#include "geometry/rigid.hpp"

namespace posemotion::motion {

Motion::Motion(const Eigen::Matrix4d& H_start, const Eigen::Matrix4d& H_end, const MotionLimits& limits)
    : H_B_(geometry::validate_rigid(H_start, "H_start")), H_E_(geometry::validate_rigid(H_end, "H_end")) {
  limits.validate();
  path_ = classify_path(H_B_, H_E_);
  profile_limits_ = choose_profile_limits(path_, limits);
  double distance = 0.0;
  if (path_.kind == MotionKind::Linear) distance = path_.length;
  if (path_.kind == MotionKind::Rotation || path_.kind == MotionKind::Screw) distance = path_.screw.angle;
  if (path_.kind != MotionKind::None) {
    const ProfileLimits& p = profile_limits_;
    if (!(p.velocity > 0.0 && p.acceleration > 0.0 && p.jerk > 0.0 && std::isfinite(p.velocity) &&
          std::isfinite(p.acceleration) && std::isfinite(p.jerk))) {
      throw std::logic_error("Motion: internal error, no feasible profile limits");
    }
    profile_ = SoftMotionProfile(distance, p.velocity, p.acceleration, p.jerk);
  }
  const Eigen::Matrix3d K = geometry::skew(path_.screw.axis);
  const Eigen::Matrix3d R_B = H_B_.topLeftCorner<3, 3>();
  KR_ = K * R_B;
  K2R_ = K * KR_;
}

namespace {
// sin q, cos q and 1 - cos q (without cancellation for small q), computed once per sample.
struct Trig {
  double s, c, omc;
  explicit Trig(double q) : s(std::sin(q)), c(std::cos(q)), omc(c > 0.0 ? s * s / (1.0 + c) : 1.0 - c) {}
};
}  // namespace

Eigen::Matrix4d Motion::pose_at_coordinate(double q) const {
  Eigen::Matrix4d H = H_B_;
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
      out->pose = H_B_;
      if (!derivatives) return;
      out->twist.setZero();
      out->acceleration.setZero();
      out->jerk.setZero();
      return;
    case MotionKind::Linear: {
      out->pose = H_B_;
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
      out->pose = H_B_;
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
  fill(profile_.evaluate(t), &out, true);
  return out;
}

Eigen::Matrix4d Motion::pose(double t) const { return pose_at_coordinate(profile_.evaluate(t).position); }

}  // namespace posemotion::motion
