#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/camera.hpp"

using namespace posemotion::geometry;

namespace {
const double kPi = std::acos(-1.0);

Eigen::Matrix3d lm_intrinsics() {
  Eigen::Matrix3d K;
  K << 572.4114, 0.7, 325.2611, 0, 573.57043, 242.04899, 0, 0, 1;
  return K;
}

Eigen::Matrix3d rotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

std::string message_of(const Eigen::Matrix3d& K, const std::string& name) {
  try {
    validate_intrinsics(K, name);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Camera, ProjectThenBackprojectReturnsTheCameraFramePoints) {
  const Eigen::Matrix3d K = lm_intrinsics();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = rotation({0.2, -1.0, 0.4}, 0.7);
  T.topRightCorner<3, 1>() << 0.05, -0.02, 0.8;
  Points3 obj = Points3::Random(200, 3) * 0.1;
  const Pixels2 uv = project(obj, T, K);
  Points3 cam(obj.rows(), 3);
  for (Eigen::Index i = 0; i < obj.rows(); ++i)
    cam.row(i) = (T.topLeftCorner<3, 3>() * obj.row(i).transpose() + T.topRightCorner<3, 1>()).transpose();
  const Points3 back = backproject(uv, cam.col(2), K);
  EXPECT_LT((back - cam).cwiseAbs().maxCoeff(), 1e-12);
  // The optical centre lands on the principal point.
  const Pixels2 c = project(Points3(Eigen::RowVector3d(0, 0, 2.0)), Eigen::Matrix4d::Identity(), K);
  EXPECT_NEAR(c(0, 0), K(0, 2), 1e-12);
  EXPECT_NEAR(c(0, 1), K(1, 2), 1e-12);
}

TEST(Camera, PointsAtOrBehindTheCameraProjectToNaN) {
  Points3 P(3, 3);
  P << 0.1, 0.1, 0.0, 0.1, 0.1, -0.5, 0.1, 0.1, 0.5;
  const Pixels2 uv = project(P, Eigen::Matrix4d::Identity(), lm_intrinsics());
  EXPECT_TRUE(std::isnan(uv(0, 0)) && std::isnan(uv(0, 1)));
  EXPECT_TRUE(std::isnan(uv(1, 0)) && std::isnan(uv(1, 1)));
  EXPECT_TRUE(std::isfinite(uv(2, 0)) && std::isfinite(uv(2, 1)));
}

TEST(Camera, BackprojectRejectsMismatchedDepths) {
  EXPECT_THROW(backproject(Pixels2::Zero(3, 2), Eigen::VectorXd::Ones(2), lm_intrinsics()), std::invalid_argument);
}

TEST(Camera, RotationAngleIsAccurateNearZeroAndNearPi) {
  const Eigen::Matrix3d Ra = rotation({1, 2, 3}, 1.1);
  EXPECT_EQ(rotation_angle(Ra, Ra), 0.0);
  for (const double a : {1e-9, 1e-6, 0.3, 2.0, kPi - 1e-6, kPi - 1e-9, kPi}) {
    const Eigen::Matrix3d Rb = Ra * rotation({-0.3, 0.5, 0.8}, a);
    // Relative accuracy near 0 (acos of the trace alone gives 0 below about 1e-8),
    // absolute near pi.
    EXPECT_NEAR(rotation_angle(Ra, Rb), a, std::max(1e-6 * a, 1e-12) + 4e-15) << "angle " << a;
    EXPECT_NEAR(rotation_angle(Rb, Ra), a, std::max(1e-6 * a, 1e-12) + 4e-15) << "angle " << a;
  }
}

TEST(Camera, InvalidIntrinsicsAreRejectedNamingTheArgument) {
  EXPECT_NO_THROW(validate_intrinsics(lm_intrinsics(), "K"));
  Eigen::Matrix3d K = lm_intrinsics();
  K(0, 0) = -1.0;
  EXPECT_NE(message_of(K, "K_scene").find("K_scene: focal lengths"), std::string::npos);
  K = lm_intrinsics();
  K(1, 1) = 0.0;
  EXPECT_NE(message_of(K, "K").find("focal"), std::string::npos);
  K = lm_intrinsics();
  K(0, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message_of(K, "K").find("K: intrinsics contain NaN"), std::string::npos);
  K = lm_intrinsics();
  K(2, 2) = 2.0;
  EXPECT_NE(message_of(K, "template K").find("template K: expected [[fx, s, cx]"), std::string::npos);
  K = lm_intrinsics();
  K(1, 0) = 0.1;
  EXPECT_THROW(validate_intrinsics(K, "K"), std::invalid_argument);
  EXPECT_THROW(project(Points3::Zero(1, 3), Eigen::Matrix4d::Identity(), K), std::invalid_argument);
}
