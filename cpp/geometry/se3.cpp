#include "geometry/se3.hpp"

#include <cmath>

#include "geometry/rigid.hpp"

namespace posemotion::geometry {
namespace {
// Below these angles the closed forms lose digits to cancellation; the truncated series
// are exact to double precision there (next term below 1e-20 relative).
constexpr double kSeriesSmall = 1e-4;
constexpr double kSeriesCubic = 2e-2;
// Above this angle (cos theta < -0.9) the axis is taken from the symmetric part of R:
// the skew part's norm sin(theta) gets small and its direction loses relative precision.
constexpr double kNearPiCos = -0.9;
}  // namespace

double sinc(double t) {
  const double t2 = t * t;
  if (std::abs(t) < kSeriesSmall) return 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0);
  return std::sin(t) / t;
}

double one_minus_cos_over_t2(double t) {
  const double t2 = t * t;
  if (std::abs(t) < kSeriesSmall) return 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0);
  const double s = std::sin(0.5 * t);  // 1 - cos t = 2 sin^2(t/2): no cancellation
  return 2.0 * s * s / t2;
}

double t_minus_sin_over_t3(double t) {
  const double t2 = t * t;
  if (std::abs(t) < kSeriesCubic) {
    return 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0));
  }
  return (t - std::sin(t)) / (t2 * t);
}

double left_jacobian_inverse_coefficient(double t) {
  const double t2 = t * t;
  if (std::abs(t) < kSeriesCubic) {
    return 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
  }
  const double h = 0.5 * t;
  return (1.0 - h * std::cos(h) / std::sin(h)) / t2;
}

Eigen::Matrix3d rodrigues(const Eigen::Vector3d& n, double angle) {
  const Eigen::Matrix3d K = skew(n);
  const double s = std::sin(angle);
  const double h = std::sin(0.5 * angle);
  return Eigen::Matrix3d::Identity() + s * K + (2.0 * h * h) * (K * K);
}

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w) {
  const double t = w.norm();
  const Eigen::Matrix3d W = skew(w);
  return Eigen::Matrix3d::Identity() + sinc(t) * W + one_minus_cos_over_t2(t) * (W * W);
}

AxisAngle so3_axis_angle(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d s_axis = vee(R);  // = sin(theta) * axis
  const double s = s_axis.norm();
  const double c = 0.5 * (R.trace() - 1.0);
  const double theta = std::atan2(s, c);
  if (c >= kNearPiCos) {
    if (s == 0.0) return {Eigen::Vector3d::UnitX(), 0.0};
    return {s_axis / s, theta};
  }
  // Near pi: (R + R^T)/2 - cos(theta) I = (1 - cos theta) n n^T.
  const Eigen::Matrix3d B = 0.5 * (R + R.transpose()) - c * Eigen::Matrix3d::Identity();
  int k = 0;
  B.diagonal().maxCoeff(&k);
  Eigen::Vector3d n = B.col(k) / std::sqrt(B(k, k) * (1.0 - c));
  n.normalize();
  // Sign from the skew part (sin(theta) > 0 for theta < pi); exactly at pi the skew part
  // vanishes and n keeps n_k > 0 (the documented deterministic choice).
  if (n.dot(s_axis) < 0.0) n = -n;
  return {n, theta};
}

Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  const AxisAngle aa = so3_axis_angle(R);
  return aa.angle * aa.axis;
}

Eigen::Matrix4d se3_exp(const Vector6d& xi) {
  const Eigen::Vector3d w = xi.head<3>();
  const Eigen::Vector3d v = xi.tail<3>();
  const double t = w.norm();
  const Eigen::Matrix3d W = skew(w);
  const Eigen::Matrix3d W2 = W * W;
  const double b = one_minus_cos_over_t2(t);
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  H.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() + sinc(t) * W + b * W2;
  const Eigen::Matrix3d V = Eigen::Matrix3d::Identity() + b * W + t_minus_sin_over_t3(t) * W2;
  H.topRightCorner<3, 1>() = V * v;
  return H;
}

Vector6d se3_log(const Eigen::Matrix4d& H) {
  const Eigen::Matrix3d R = H.topLeftCorner<3, 3>();
  const AxisAngle aa = so3_axis_angle(R);
  const Eigen::Vector3d w = aa.angle * aa.axis;
  const Eigen::Matrix3d W = skew(w);
  // V^-1 = I - W/2 + D W^2 with D = (1 - (t/2) cot(t/2)) / t^2; finite up to and at pi.
  const Eigen::Matrix3d Vinv =
      Eigen::Matrix3d::Identity() - 0.5 * W + left_jacobian_inverse_coefficient(aa.angle) * (W * W);
  Vector6d xi;
  xi.head<3>() = w;
  xi.tail<3>() = Vinv * H.topRightCorner<3, 1>();
  return xi;
}

}  // namespace posemotion::geometry
