// SE(3) exp/log (cpp/geometry/se3.hpp): identities on random, near-identity and near-pi
// elements, the deterministic choice exactly at pi, and the series coefficients.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "geometry/rigid.hpp"
#include "geometry/se3.hpp"

namespace g = posemotion::geometry;
using g::Vector6d;

namespace {
constexpr double kPi = 3.14159265358979323846;
const double kAngles[] = {0.0, 1e-12, 1e-8, 1e-5, 1e-3, 0.5, 2.0, kPi - 1e-3, kPi - 1e-6, kPi - 1e-9, kPi};

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

double rotation_distance(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return g::so3_log(A * B.transpose()).norm();
}
}  // namespace

TEST(Se3, RodriguesMatchesEigenAngleAxis) {
  std::mt19937_64 rng(1);
  for (double a : kAngles) {
    const Eigen::Vector3d n = random_unit(rng);
    const Eigen::Matrix3d ref = Eigen::AngleAxisd(a, n).toRotationMatrix();
    EXPECT_LT((g::rodrigues(n, a) - ref).cwiseAbs().maxCoeff(), 1e-15) << a;
    EXPECT_LT((g::so3_exp(a * n) - ref).cwiseAbs().maxCoeff(), 1e-15) << a;
  }
}

TEST(Se3, AxisAngleRecoversEveryAngleIncludingNearPi) {
  std::mt19937_64 rng(2);
  for (int rep = 0; rep < 200; ++rep) {
    for (double a : kAngles) {
      const Eigen::Vector3d n = random_unit(rng);
      const g::AxisAngle aa = g::so3_axis_angle(Eigen::AngleAxisd(a, n).toRotationMatrix());
      // acos-based extraction would lose everything at 1e-12 and ~1e-8 relative near pi.
      EXPECT_NEAR(aa.angle, a, 4e-16 * std::max(1.0, a)) << a;
      if (a > 1e-9 && a < kPi) {
        EXPECT_LT((aa.axis - n).norm(), a < 1e-6 ? 1e-6 : 1e-9) << a;
      }
      if (a == kPi) EXPECT_LT(std::min((aa.axis - n).norm(), (aa.axis + n).norm()), 1e-9);
    }
  }
}

TEST(Se3, AxisSignExactlyAtPiIsDeterministic) {
  // R = 2 n n^T - I is a rotation by exactly pi about +-n; the documented choice makes the
  // component of the largest |n_k| positive, whatever sign n was given with.
  const Eigen::Vector3d n = Eigen::Vector3d(-0.3, 0.8, -0.52).normalized();
  const Eigen::Matrix3d R = 2.0 * n * n.transpose() - Eigen::Matrix3d::Identity();
  const g::AxisAngle aa = g::so3_axis_angle(R);
  EXPECT_DOUBLE_EQ(aa.angle, kPi);
  EXPECT_GT(aa.axis.y(), 0.0);
  EXPECT_LT((aa.axis - n * (n.y() > 0 ? 1 : -1)).norm(), 1e-15);
  EXPECT_LT((g::so3_exp(g::so3_log(R)) - R).cwiseAbs().maxCoeff(), 1e-15);
  // Conjugated pi rotations (Sophus-style): Q R Q^T has axis Q n.
  std::mt19937_64 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Matrix3d Q = Eigen::AngleAxisd(2.0, random_unit(rng)).toRotationMatrix();
    const Eigen::Matrix3d Rc = Q * R * Q.transpose();
    const g::AxisAngle c = g::so3_axis_angle(Rc);
    EXPECT_NEAR(c.angle, kPi, 1e-7);
    EXPECT_LT(std::min((c.axis - Q * n).norm(), (c.axis + Q * n).norm()), 1e-7);
    EXPECT_LT((g::so3_exp(c.angle * c.axis) - Rc).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(Se3, LogIsContinuousUpToPi) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.9, 0.4).normalized();
  for (double eps : {1e-3, 1e-6, 1e-9, 1e-12}) {
    const Eigen::Vector3d w = g::so3_log(Eigen::AngleAxisd(kPi - eps, n).toRotationMatrix());
    EXPECT_LT((w - (kPi - eps) * n).norm(), 1e-9) << eps;  // same sign as n, no flip
  }
}

TEST(Se3, ExpOfLogIsIdentityOnRandomPoses) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int rep = 0; rep < 500; ++rep) {
    for (double a : kAngles) {
      Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
      H.topLeftCorner<3, 3>() = Eigen::AngleAxisd(a, random_unit(rng)).toRotationMatrix();
      H.topRightCorner<3, 1>() << u(rng), u(rng), u(rng);
      const Eigen::Matrix4d back = g::se3_exp(g::se3_log(H));
      EXPECT_LT((back - H).cwiseAbs().maxCoeff(), 2e-15 * (1.0 + 4.0)) << a;
    }
  }
}

TEST(Se3, LogOfExpIsIdentityBelowPi) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int rep = 0; rep < 300; ++rep) {
    for (double a : kAngles) {
      if (a >= kPi - 1e-9) continue;  // the log is not unique at pi
      Vector6d xi;
      xi << a * random_unit(rng), u(rng), u(rng), u(rng);
      const Vector6d back = g::se3_log(g::se3_exp(xi));
      // Near pi V^-1 amplifies the rotation's rounding by ~1/(pi - a).
      const double tol = a > 3.0 ? 1e-15 / (kPi - a) + 1e-13 : 1e-13;
      EXPECT_LT((back - xi).cwiseAbs().maxCoeff(), tol) << a;
    }
  }
}

TEST(Se3, SeriesCoefficientsMatchLongDoubleAcrossTheirThresholds) {
  for (double t : {1e-9, 5e-5, 9.9e-5, 1.01e-4, 3e-3, 1.99e-2, 2.01e-2, 0.3, 1.5, 3.0, kPi}) {
    const long double x = t;
    const long double s = std::sin(x), c = std::cos(x);
    const long double ref_sinc = s / x;
    const long double ref_b = 2.0L * std::sin(x / 2) * std::sin(x / 2) / (x * x);
    EXPECT_NEAR(g::sinc(t), static_cast<double>(ref_sinc), 3e-16) << t;
    EXPECT_NEAR(g::one_minus_cos_over_t2(t), static_cast<double>(ref_b), 3e-16) << t;
    if (t > 1e-3) {  // long double itself cancels below
      const long double ref_c = (x - s) / (x * x * x);
      const long double ref_d = (1.0L - (x / 2) * std::cos(x / 2) / std::sin(x / 2)) / (x * x);
      EXPECT_NEAR(g::t_minus_sin_over_t3(t), static_cast<double>(ref_c), 1e-13) << t;
      EXPECT_NEAR(g::left_jacobian_inverse_coefficient(t), static_cast<double>(ref_d), 1e-13) << t;
    } else {
      EXPECT_NEAR(g::t_minus_sin_over_t3(t), 1.0 / 6.0 - t * t / 120.0, 1e-16);
      EXPECT_NEAR(g::left_jacobian_inverse_coefficient(t), 1.0 / 12.0 + t * t / 720.0, 1e-16);
    }
    (void)c;
  }
}
