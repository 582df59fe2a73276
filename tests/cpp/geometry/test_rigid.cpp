#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "geometry/rigid.hpp"

using posemotion::geometry::rigid_inverse;
using posemotion::geometry::skew;
using posemotion::geometry::validate_rigid;
using posemotion::geometry::vee;

TEST(Rigid, SkewIsCrossProductAndVeeInvertsIt) {
  const Eigen::Vector3d w(0.3, -1.2, 2.5), x(-0.7, 0.4, 1.1);
  EXPECT_LT((skew(w) * x - w.cross(x)).norm(), 1e-15);
  EXPECT_LT((vee(skew(w)) - w).norm(), 1e-15);
}

TEST(Rigid, ReportPoseH1IsProjectedOntoSO3) {
  // H1 of the report's validation example (section 4.4.1), printed to 4 digits.
  Eigen::Matrix4d H1;
  // One matrix row per line:
  // clang-format off
  H1 << 0.2334, 0, -0.9724, 0.632,
        0, 1, 0, 0,
        0.9724, 0, 0.2334, -0.1517,
        0, 0, 0, 1;
  // clang-format on
  const Eigen::Matrix4d H = validate_rigid(H1, "H1");
  const Eigen::Matrix3d R = H.topLeftCorner<3, 3>();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  EXPECT_LT((R - H1.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_TRUE((H.topRightCorner<3, 1>() == H1.topRightCorner<3, 1>()));
}

TEST(Rigid, RejectsNaNBadLastRowScaleAndReflection) {
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  H(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate_rigid(H), std::invalid_argument);
  H = Eigen::Matrix4d::Identity();
  H(3, 0) = 0.5;
  EXPECT_THROW(validate_rigid(H), std::invalid_argument);
  H = Eigen::Matrix4d::Identity();
  H.topLeftCorner<3, 3>() *= 1.01;
  EXPECT_THROW(validate_rigid(H), std::invalid_argument);
  H = Eigen::Matrix4d::Identity();
  H(2, 2) = -1.0;
  try {
    validate_rigid(H, "H_end");
    FAIL() << "reflection accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("H_end"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("reflection"), std::string::npos);
  }
}

TEST(Rigid, InverseComposesToIdentity) {
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  H.topLeftCorner<3, 3>() = Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  H.topRightCorner<3, 1>() = Eigen::Vector3d(0.1, -0.2, 0.3);
  EXPECT_LT((rigid_inverse(H) * H - Eigen::Matrix4d::Identity()).norm(), 1e-14);
}
