// Motions (cpp/motion/motion.hpp): classification, the report's validation example
// (section 4.4.1), the report's screw construction against se3_log, limits, clamping and
// bad input. The randomized property test is test_motion_property.cpp.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "geometry/rigid.hpp"
#include "geometry/se3.hpp"
#include "motion/motion.hpp"
#include "motion/motion_sequence.hpp"

namespace m = posemotion::motion;
namespace g = posemotion::geometry;

namespace {
// The report's poses H0..H5 (section 4.4.1), as in python/posemotion/report_example.py.
Eigen::Matrix4d report_pose(int i) {
  Eigen::Matrix4d H;
  switch (i) {
    case 0: H << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, -0.65, 0, 0, 0, 1; break;
    case 1: H << 0.2334, 0, -0.9724, 0.632, 0, 1, 0, 0, 0.9724, 0, 0.2334, -0.1517, 0, 0, 0, 1; break;
    case 2: H << 1, 0, 0, 0.15, 0, 0, -1, 0.4, 0, 1, 0, -0.32, 0, 0, 0, 1; break;
    case 3: H << 1, 0, 0, 0.15, 0, 0, -1, 0.46, 0, 1, 0, -0.32, 0, 0, 0, 1; break;
    case 4: H << 1, 0, 0, 0.15, 0, 0, -1, 0.5, 0, 1, 0, -0.3, 0, 0, 0, 1; break;
    default: H << 0, -1, 0, 0.15, 0, 0, -1, 0.5, 1, 0, 0, -0.3, 0, 0, 0, 1; break;
  }
  return H;
}

m::MotionLimits limits(double v, double w, double a = 0.5, double j = 2.0, double aw = 2.0, double jw = 10.0) {
  m::MotionLimits l;
  l.linear_velocity = m::Limit::norm(v);
  l.linear_acceleration = m::Limit::norm(a);
  l.linear_jerk = m::Limit::norm(j);
  l.angular_velocity = m::Limit::norm(w);
  l.angular_acceleration = m::Limit::norm(aw);
  l.angular_jerk = m::Limit::norm(jw);
  return l;
}

// Peak over a dense sampling of |angular velocity| and |linear velocity|.
std::pair<double, double> peak_speeds(const m::Motion& mo, Eigen::Vector3d* peak_abs_v = nullptr) {
  double w = 0, v = 0;
  Eigen::Vector3d axes = Eigen::Vector3d::Zero();
  for (int k = 0; k <= 20000; ++k) {
    const m::SetPoint s = mo.sample(mo.duration() * k / 20000.0);
    w = std::max(w, s.twist.head<3>().norm());
    v = std::max(v, s.twist.tail<3>().norm());
    axes = axes.cwiseMax(s.twist.tail<3>().cwiseAbs());
  }
  if (peak_abs_v) *peak_abs_v = axes;
  return {w, v};
}

void expect_ends_at_poses(const m::Motion& mo, const Eigen::Matrix4d& A, const Eigen::Matrix4d& B) {
  const Eigen::Matrix4d HA = g::validate_rigid(A), HB = g::validate_rigid(B);
  EXPECT_LT((mo.pose(0.0) - HA).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((mo.pose(mo.duration()) - HB).cwiseAbs().maxCoeff(), 1e-12);
}
}  // namespace

TEST(ReportExample, Motion1IsAZeroPitchScrewLimitedByLinearVelocity) {
  const m::Motion mo(report_pose(0), report_pose(1), limits(0.2, 1.0));
  EXPECT_EQ(mo.kind(), m::MotionKind::Screw);
  EXPECT_NEAR(mo.screw().pitch, 0.0, 5e-4);
  EXPECT_NEAR(mo.screw().r.norm(), 0.65, 5e-4);
  EXPECT_NEAR(std::abs(mo.screw().axis.y()), 1.0, 1e-12);
  const auto [w, v] = peak_speeds(mo);
  EXPECT_NEAR(w, 0.2 / mo.screw().r.norm(), 1e-9);  // eq. 4.88: 0.3077 rad/s
  EXPECT_NEAR(w, 0.3077, 5e-4);
  EXPECT_LE(v, 0.2 * (1 + 1e-12));
  EXPECT_GT(v, 0.2 * (1 - 1e-9));
  expect_ends_at_poses(mo, report_pose(0), report_pose(1));
}

TEST(ReportExample, Motion2IsANegativePitchScrewLimitedByAngularVelocity) {
  const m::Motion mo(report_pose(1), report_pose(2), limits(2.0, 0.5, 5.0, 20.0));
  EXPECT_EQ(mo.kind(), m::MotionKind::Screw);
  EXPECT_NEAR(mo.screw().pitch, -0.1018, 5e-5);
  EXPECT_NEAR(mo.screw().r.norm(), 0.371, 5e-4);
  const auto [w, v] = peak_speeds(mo);
  EXPECT_NEAR(w, 0.5, 1e-12);
  EXPECT_LT(v, 2.0);
  expect_ends_at_poses(mo, report_pose(1), report_pose(2));
}

TEST(ReportExample, Motion4PerAxisVelocityPutsZAtItsLimit) {
  m::MotionLimits l = limits(1, 1);
  l.linear_velocity = m::Limit::axes({0.03, 0.06, 0.02});
  const m::Motion mo(report_pose(3), report_pose(4), l);
  EXPECT_EQ(mo.kind(), m::MotionKind::Linear);
  Eigen::Vector3d axes;
  const auto [w, v] = peak_speeds(mo, &axes);
  EXPECT_NEAR(v, 0.02 * std::sqrt(5.0), 1e-12);  // 0.0447 m/s
  EXPECT_NEAR(axes.z(), 0.02, 1e-12);
  EXPECT_LT(axes.y(), 0.06);
  EXPECT_EQ(w, 0.0);
  expect_ends_at_poses(mo, report_pose(3), report_pose(4));
}

TEST(ReportExample, Motion5PerAxisAngularVelocityPeaksAt03) {
  m::MotionLimits l = limits(1, 1);
  l.angular_velocity = m::Limit::axes({0.2, 0.3, 0.4});
  const m::Motion mo(report_pose(4), report_pose(5), l);
  EXPECT_EQ(mo.kind(), m::MotionKind::Rotation);
  const auto [w, v] = peak_speeds(mo);
  EXPECT_NEAR(w, 0.3, 1e-12);
  EXPECT_EQ(v, 0.0);
  expect_ends_at_poses(mo, report_pose(4), report_pose(5));
}

TEST(ReportExample, Motion3IsLinear) {
  const m::Motion mo(report_pose(2), report_pose(3), limits(0.1, 1));
  EXPECT_EQ(mo.kind(), m::MotionKind::Linear);
  EXPECT_NEAR(mo.path().length, 0.06, 1e-15);
}

TEST(ScrewParameters, ReportConstructionAgreesWithSe3Log) {
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix4d A = g::validate_rigid(report_pose(i)), B = g::validate_rigid(report_pose(i + 1));
    const m::PathGeometry p = m::classify_path(A, B);
    const m::ScrewParameters r =
        m::report_screw_parameters(A.topRightCorner<3, 1>(), B.topRightCorner<3, 1>(), p.screw.axis, p.screw.angle);
    EXPECT_NEAR(r.pitch, p.screw.pitch, 1e-12);
    EXPECT_LT((r.r - p.screw.r).norm(), 1e-12);
    EXPECT_LT((r.r90 - p.screw.r90).norm(), 1e-12);
  }
}

TEST(Motion, ExplicitHelixEqualsExponentialPath) {
  // H(s) = exp(s log(H_E H_B^-1)) H_B (report's world-frame form) == the explicit helix.
  const Eigen::Matrix4d A = g::validate_rigid(report_pose(1)), B = report_pose(2);
  const m::Motion mo(A, B, limits(1, 1));
  for (int k = 0; k <= 10; ++k) {
    const double s = k / 10.0;
    const Eigen::Matrix4d ref = g::se3_exp(s * mo.path().twist) * A;
    EXPECT_LT((mo.pose_at_coordinate(s * mo.screw().angle) - ref).cwiseAbs().maxCoeff(), 1e-14);
    // ... and the body-frame form H_B exp(s log(H_B^-1 H_E)) traces the same curve.
    const Eigen::Matrix4d body = A * g::se3_exp(s * g::se3_log(g::rigid_inverse(A) * g::validate_rigid(B)));
    EXPECT_LT((body - ref).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(Motion, KindsAndNoMotion) {
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d T = I;
  T(0, 3) = 1e-13;
  const m::Motion none(I, T, limits(1, 1));
  EXPECT_EQ(none.kind(), m::MotionKind::None);
  EXPECT_EQ(none.duration(), 0.0);
  EXPECT_EQ(none.sample(5.0).twist.norm(), 0.0);
  Eigen::Matrix4d R = I;
  R.topLeftCorner<3, 3>() = Eigen::AngleAxisd(1e-9, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_EQ(m::Motion(I, R, limits(1, 1)).kind(), m::MotionKind::Rotation);
  R(0, 3) = 0.5;
  EXPECT_EQ(m::Motion(I, R, limits(1, 1)).kind(), m::MotionKind::Screw);
}

TEST(Motion, TimesAreClampedAndNaNRejected) {
  const m::Motion mo(report_pose(0), report_pose(1), limits(0.2, 1));
  EXPECT_LT((mo.pose(-3.0) - mo.pose(0.0)).norm(), 1e-300);
  EXPECT_LT((mo.pose(mo.duration() + 7) - mo.pose(mo.duration())).norm(), 1e-300);
  EXPECT_EQ(mo.sample(mo.duration() + 1).twist.norm(), 0.0);
  EXPECT_EQ(mo.sample(-1).acceleration.norm(), 0.0);
  EXPECT_THROW(mo.pose(std::nan("")), std::invalid_argument);
}

TEST(Motion, BadInputNamesTheArgument) {
  Eigen::Matrix4d bad = Eigen::Matrix4d::Identity();
  bad(0, 0) = 1.01;
  try {
    m::Motion(bad, Eigen::Matrix4d::Identity(), limits(1, 1));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("H_start"), std::string::npos);
  }
  try {
    m::Motion(Eigen::Matrix4d::Identity(), Eigen::Matrix4d::Identity(), limits(1, -1));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("angular_velocity"), std::string::npos);
  }
  m::MotionLimits l = limits(1, 1);
  l.linear_jerk = m::Limit::axes({1, std::nan(""), 1});
  EXPECT_THROW(m::Motion(Eigen::Matrix4d::Identity(), report_pose(0), l), std::invalid_argument);
  l.linear_jerk = m::Limit::axes({1, 0, 1});
  EXPECT_THROW(m::Motion(Eigen::Matrix4d::Identity(), report_pose(0), l), std::invalid_argument);
}

TEST(MotionSequence, StartTimesFollowEq56AndPoseIsHeldDuringRests) {
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 6; ++i) poses.push_back(report_pose(i));
  const m::MotionSequence seq(poses, {limits(0.2, 1)}, {2.0}, 1.5);
  ASSERT_EQ(seq.motions().size(), 5u);
  EXPECT_EQ(seq.start_times()[0], 1.5);
  for (std::size_t n = 1; n < 5; ++n) {
    EXPECT_NEAR(seq.start_times()[n], seq.start_times()[n - 1] + seq.motions()[n - 1].duration() + 2.0, 1e-12);
    const double t_end = seq.start_times()[n] - 2.0;  // end of motion n-1
    const Eigen::Matrix4d H = g::validate_rigid(poses[n]);
    for (double dt : {0.0, 0.5, 1.0, 1.999}) {
      EXPECT_LT((seq.pose(t_end + dt) - H).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_EQ(seq.sample(t_end + dt + 1e-9).twist.norm(), 0.0);
    }
    EXPECT_LT((seq.pose(seq.start_times()[n]) - H).cwiseAbs().maxCoeff(), 1e-15);
  }
  EXPECT_LT((seq.pose(seq.end_time() + 10) - g::validate_rigid(poses[5])).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((seq.pose(0.0) - poses[0]).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_THROW(m::MotionSequence({poses[0]}, {limits(1, 1)}, {2.0}, 0.0), std::invalid_argument);
  EXPECT_THROW(m::MotionSequence(poses, {limits(1, 1), limits(1, 1)}, {2.0}, 0.0), std::invalid_argument);
  EXPECT_THROW(m::MotionSequence(poses, {limits(1, 1)}, {-1.0}, 0.0), std::invalid_argument);
}
