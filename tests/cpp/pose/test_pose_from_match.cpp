#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pose/nms3d.hpp"
#include "pose/pose_from_match.hpp"

using namespace posemotion::pose;

namespace {

Eigen::Matrix3d kinect_K() {
  Eigen::Matrix3d K;
  K << 572.4, 0, 325.3, 0, 573.6, 242.0, 0, 0, 1;
  return K;
}

Eigen::Vector2d project(const Eigen::Matrix3d& K, const Eigen::Matrix4d& T, const Eigen::Vector3d& X) {
  const Eigen::Vector3d p = K * (T.topLeftCorner<3, 3>() * X + T.topRightCorner<3, 1>());
  return p.head<2>() / p.z();
}

// A template learnt looking at the object origin from 0.6 m, object tilted.
TemplateView make_view() {
  TemplateView v;
  v.K = kinect_K();
  v.T_cam_obj.topLeftCorner<3, 3>() =
      (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  v.T_cam_obj.topRightCorner<3, 1>() = Eigen::Vector3d(0, 0, 0.6);
  v.box_origin_px = Eigen::Vector2d(280.0, 200.0);
  return v;
}

}  // namespace

TEST(PoseFromMatch, AtTheTrainingPlaceItReturnsTheTrainingPose) {
  const TemplateView v = make_view();
  const Eigen::Matrix4d T = pose_from_match(v, v.box_origin_px.x(), v.box_origin_px.y(), v.K, 0.0,
                                            Eigen::Vector2d(40, 40), std::numeric_limits<double>::quiet_NaN());
  EXPECT_LT((T - v.T_cam_obj).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PoseFromMatch, RollAboutTheOpticalAxisRotatesTheImageExactly) {
  // Origin on the principal ray: a camera roll turns the image about the principal point,
  // so the pivot is the principal point (in box coordinates). Exact only for square pixels
  // (fx == fy): with fx != fy a camera roll also shears the image slightly.
  TemplateView v = make_view();
  v.K(1, 1) = v.K(0, 0);
  const Eigen::Vector2d pp(v.K(0, 2), v.K(1, 2));
  const Eigen::Vector2d pivot = pp - v.box_origin_px;
  const double roll = 0.31;
  const Eigen::Matrix4d T = pose_from_match(v, v.box_origin_px.x(), v.box_origin_px.y(), v.K, roll, pivot,
                                            std::numeric_limits<double>::quiet_NaN());
  const double c = std::cos(roll), s = std::sin(roll);
  for (const Eigen::Vector3d X :
       {Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0, -0.04, 0.02), Eigen::Vector3d(0.03, 0.03, -0.03)}) {
    const Eigen::Vector2d d = project(v.K, v.T_cam_obj, X) - pp;
    const Eigen::Vector2d expected = pp + Eigen::Vector2d(c * d.x() - s * d.y(), s * d.x() + c * d.y());
    EXPECT_LT((project(v.K, T, X) - expected).norm(), 1e-9);
  }
}

TEST(PoseFromMatch, ShiftedMatchMovesTheObjectAlongItsRayAndKeepsItsLook) {
  // A small object found 150 px right and 80 px down, 0.9 m deep: the pose's projection of
  // the object's points must look like the template shifted (weak-perspective check), and
  // its origin must project where the match says.
  const TemplateView v = make_view();
  const double dx = 150, dy = 80, z = 0.9;
  const Eigen::Matrix4d T =
      pose_from_match(v, v.box_origin_px.x() + dx, v.box_origin_px.y() + dy, v.K, 0.0, Eigen::Vector2d(40, 40), z);
  EXPECT_NEAR(T(2, 3), z, 1e-12);
  const Eigen::Vector2d o_t = project(v.K, v.T_cam_obj, Eigen::Vector3d::Zero());
  EXPECT_LT((project(v.K, T, Eigen::Vector3d::Zero()) - (o_t + Eigen::Vector2d(dx, dy))).norm(), 1e-9);
  // The object is seen from the same direction: the viewing ray expressed in the object
  // frame is unchanged.
  const Eigen::Vector3d ray_obj_t =
      v.T_cam_obj.topLeftCorner<3, 3>().transpose() * v.T_cam_obj.topRightCorner<3, 1>().normalized();
  const Eigen::Vector3d ray_obj_s = T.topLeftCorner<3, 3>().transpose() * T.topRightCorner<3, 1>().normalized();
  EXPECT_LT((ray_obj_s - ray_obj_t).norm(), 1e-12);
  // So it looks like the scaled template up to the perspective stretch of an off-axis view
  // (15 degrees off axis here: a few per cent of the object's 25 px image size).
  const double scale = v.T_cam_obj(2, 3) / z;
  for (const Eigen::Vector3d X : {Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d(0, 0.02, 0.01)}) {
    const Eigen::Vector2d rel_t = project(v.K, v.T_cam_obj, X) - o_t;
    const Eigen::Vector2d rel_s = project(v.K, T, X) - project(v.K, T, Eigen::Vector3d::Zero());
    EXPECT_LT((rel_s - scale * rel_t).norm(), 0.06 * rel_t.norm() * scale + 0.05) << "point " << X.transpose();
  }
}

TEST(PoseFromMatch, WithoutDepthTheDistanceScalesWithFocalLength) {
  const TemplateView v = make_view();
  Eigen::Matrix3d K2 = v.K;
  K2(0, 0) *= 2;
  K2(1, 1) *= 2;
  const Eigen::Matrix4d T =
      pose_from_match(v, 10, 20, K2, 0.0, Eigen::Vector2d(0, 0), std::numeric_limits<double>::quiet_NaN());
  EXPECT_NEAR(T(2, 3), 1.2, 1e-12);
}

TEST(PoseFromMatch, RejectsBadIntrinsicsAndPoses) {
  TemplateView v = make_view();
  Eigen::Matrix3d bad = v.K;
  bad(0, 0) = -1;
  EXPECT_THROW(pose_from_match(v, 0, 0, bad, 0, {0, 0}, 0.5), std::invalid_argument);
  v.T_cam_obj(0, 0) = 3;
  EXPECT_THROW(pose_from_match(v, 0, 0, kinect_K(), 0, {0, 0}, 0.5), std::invalid_argument);
  EXPECT_THROW(pose_from_match(make_view(), 0, 0, kinect_K(), 0, {0, 0}, -0.5), std::invalid_argument);
}

TEST(DepthFromFeatures, MeanOfInliersFollowsEquation326) {
  // Template: origin at 600 mm, features 10..40 mm behind/in front. Scene: object 250 mm
  // farther, one feature occluded (much closer), one without depth.
  const std::vector<double> tmpl = {590, 610, 620, 640, 605};
  std::vector<double> scene = {840, 860, 870, 890, 855};
  scene[1] = 300;  // occluder
  scene[3] = 0;    // missing depth
  const OriginDepth d = depth_from_features(scene, tmpl, 600.0);
  EXPECT_NEAR(d.z, 0.850, 1e-12);
  EXPECT_EQ(d.valid, 4);
  EXPECT_EQ(d.inliers, 3);
  EXPECT_NEAR(d.inlier_fraction, 3.0 / 5.0, 1e-12);
  EXPECT_THROW(depth_from_features({0, 0}, {1, 2}, 600.0), std::invalid_argument);
  EXPECT_THROW(depth_from_features({1}, {1, 2}, 600.0), std::invalid_argument);
}

TEST(Nms3d, KeepsTheBestPerObjectAndSeparatesClasses) {
  Eigen::Matrix<double, Eigen::Dynamic, 3> P(5, 3);
  P << 0, 0, 0.6, 0.01, 0, 0.6, 0.2, 0, 0.6, 0.005, 0, 0.6, 0.0, 0.001, 0.6;
  const std::vector<double> scores = {80, 95, 70, 90, 99};
  const std::vector<int> cls = {0, 0, 0, 0, 1};
  const auto kept = nms_3d(P, scores, cls, {0.05});
  EXPECT_EQ(kept, (std::vector<int>{4, 1, 2}));
  EXPECT_THROW(nms_3d(P, {1, 2}, cls, {0.05}), std::invalid_argument);
  EXPECT_THROW(nms_3d(P, scores, cls, {}), std::invalid_argument);
}
