// The depth refinement of hypotheses: a cube in front of a wall found again from a displaced
// start, the ray shift alone, an occluder, thread independence and bad options.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "pose/depth_refine.hpp"

#include "cube_mesh.hpp"

using namespace posemotion;
using pose::DepthRefineOptions;

namespace {
const Eigen::Matrix3d kK = (Eigen::Matrix3d() << 500.0, 0.0, 160.0, 0.0, 500.0, 120.0, 0.0, 0.0, 1.0).finished();
constexpr int kW = 320, kH = 240;

Eigen::Matrix4d at_pose(double x, double y, double z, double turn_y, double tilt_x = 0.5) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisd(turn_y, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                        Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.block<3, 1>(0, 3) << x, y, z;
  return T;
}

// Depth (mm) of the cube at T on a wall `wall_m` metres away; with `occluder`, a plate 0.5 m
// in front of the camera hides the columns from `occluder_x` on.
cv::Mat scene_depth(const render::Renderer& cube, const Eigen::Matrix4d& T, double wall_m, int occluder_x = -1) {
  render::RenderOptions ro;
  ro.width = kW;
  ro.height = kH;
  ro.color = false;
  ro.normals = false;
  const render::RenderResult r = cube.render(T, render::intrinsics_from_matrix(kK), ro);
  cv::Mat depth(kH, kW, CV_16UC1, cv::Scalar(1000.0 * wall_m));
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const size_t i = static_cast<size_t>(y * r.width + x);
      if (r.mask[i]) depth.at<uint16_t>(y + r.y0, x + r.x0) = static_cast<uint16_t>(std::lround(1000.0 * r.depth[i]));
    }
  if (occluder_x >= 0) depth.colRange(occluder_x, kW).setTo(cv::Scalar(500.0));
  return depth;
}

DepthRefineOptions options() {
  DepthRefineOptions o;
  o.tolerance = 0.01;
  o.gate = 0.02;
  o.max_turn_rad = 0.5;
  return o;
}

double turn_between(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return geometry::rotation_angle(a.topLeftCorner<3, 3>(), b.topLeftCorner<3, 3>());
}
}  // namespace

TEST(DepthRefine, FindsTheCubeAgainFromADisplacedStart) {
  const render::Renderer cube(test::colored_cube(200, 200, 200));
  const Eigen::Matrix4d truth = at_pose(0.01, -0.005, 0.9, 0.4);
  const cv::Mat depth = scene_depth(cube, truth, 1.3);
  const Eigen::Matrix4d start = at_pose(0.016, -0.001, 0.915, 0.45, 0.47);
  const auto r = pose::refine_depth(cube, cube, {start}, kK, depth, options(), 1)[0];
  EXPECT_TRUE(r.icp_accepted);
  EXPECT_LT((r.T_cam_obj.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm(), 1.5e-3);
  EXPECT_LT(turn_between(r.T_cam_obj, truth), 0.02);
  EXPECT_GT(r.depth_fraction, 0.95);
  EXPECT_GT(r.icp_fitness, 0.9);
  EXPECT_LT(r.icp_rmse, 2e-3);
}

TEST(DepthRefine, WithoutComparingAgreementsIcpIsJudgedByItsTurnAlone) {
  const render::Renderer cube(test::colored_cube(200, 200, 200));
  const Eigen::Matrix4d truth = at_pose(0.01, -0.005, 0.9, 0.4);
  const cv::Mat depth = scene_depth(cube, truth, 1.3);
  const Eigen::Matrix4d start = at_pose(0.016, -0.001, 0.915, 0.45, 0.47);
  DepthRefineOptions o = options();
  o.compare_agreement = false;
  o.gate_schedule = {1.0};  // the estimator's coarse grade: one pass, few points and iterations
  o.model_points = 300;
  o.max_iterations = 6;
  const auto coarse = pose::refine_depth(cube, cube, {start}, kK, depth, o, 1)[0];
  EXPECT_TRUE(coarse.icp_accepted);
  EXPECT_TRUE(std::isnan(coarse.depth_fraction));
  EXPECT_LT((coarse.T_cam_obj.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm(), 4e-3);
  // the full grade from the coarse result ends where it ends from the start, or closer
  const auto fine = pose::refine_depth(cube, cube, {coarse.T_cam_obj}, kK, depth, options(), 1)[0];
  EXPECT_LT((fine.T_cam_obj.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm(), 1.5e-3);
  o.max_turn_rad = 1e-12;  // a turn beyond the limit is refused whatever the agreement
  EXPECT_FALSE(pose::refine_depth(cube, cube, {start}, kK, depth, o, 1)[0].icp_accepted);
}

TEST(DepthRefine, TheRayShiftMovesAlongTheViewingRayWhenIcpIsRefused) {
  const render::Renderer cube(test::colored_cube(200, 200, 200));
  const Eigen::Matrix4d truth = at_pose(0.05, 0.02, 1.0, 0.3);
  const cv::Mat depth = scene_depth(cube, truth, 1.5);
  Eigen::Matrix4d start = truth;
  start.topRightCorner<3, 1>() *= 1.03;  // 3 cm too far along the ray
  DepthRefineOptions o = options();
  o.max_turn_rad = 1e-12;  // any turn of ICP is refused: step 1 alone
  const auto r = pose::refine_depth(cube, cube, {start}, kK, depth, o, 1)[0];
  EXPECT_FALSE(r.icp_accepted);
  const Eigen::Vector3d t = r.T_cam_obj.topRightCorner<3, 1>();
  EXPECT_LT((t - truth.topRightCorner<3, 1>()).norm(), 2e-3);
  EXPECT_LT(t.normalized().cross(truth.topRightCorner<3, 1>().normalized()).norm(), 1e-12);  // same ray
  EXPECT_EQ(turn_between(r.T_cam_obj, start), 0.0);
  EXPECT_GT(r.depth_fraction, 0.9);
}

TEST(DepthRefine, AnOccluderIsLeftOutOfTheSourceAndTheAgreement) {
  const render::Renderer cube(test::colored_cube(200, 200, 200));
  const Eigen::Matrix4d truth = at_pose(0.0, 0.0, 1.0, 0.4);
  const cv::Mat open = scene_depth(cube, truth, 1.5);
  const cv::Mat hidden = scene_depth(cube, truth, 1.5, kW / 2 + 15);  // about a third of the cube behind the plate
  const auto all = pose::visible_model_points(cube, truth, kK, kW, kH, open, 0.01, 100000);
  const auto seen = pose::visible_model_points(cube, truth, kK, kW, kH, hidden, 0.01, 100000);
  const auto ignored = pose::visible_model_points(cube, truth, kK, kW, kH, cv::Mat(), 0.01, 100000);
  EXPECT_EQ(all.rows(), ignored.rows());
  EXPECT_GT(seen.rows(), all.rows() / 2);
  EXPECT_LT(seen.rows(), 4 * all.rows() / 5);
  const Eigen::Matrix4d start = at_pose(0.005, 0.004, 1.01, 0.43);
  const auto r = pose::refine_depth(cube, cube, {start}, kK, hidden, options(), 1)[0];
  EXPECT_TRUE(r.icp_accepted);
  EXPECT_LT((r.T_cam_obj.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm(), 2e-3);
  EXPECT_GT(r.depth_fraction, 0.9);  // the hidden half is neither support nor contradiction
}

TEST(DepthRefine, AShiftOntoAnOccluderHidingMostOfTheObjectIsNotMade) {
  const render::Renderer cube(test::colored_cube(200, 200, 200));
  const Eigen::Matrix4d truth = at_pose(0.0, 0.0, 1.0, 0.4);
  const cv::Mat hidden = scene_depth(cube, truth, 1.5, kW / 2 - 10);  // most of the cube behind the plate
  const Eigen::Matrix4d start = at_pose(0.004, 0.003, 1.008, 0.42);
  DepthRefineOptions o = options();
  const auto unbounded = pose::refine_depth(cube, cube, {start}, kK, hidden, o, 1)[0];
  EXPECT_LT(unbounded.T_cam_obj(2, 3), 0.7);  // the median residual lies on the plate 0.5 m away
  o.max_ray_shift = 0.085;                    // half the cube's diameter
  const auto bounded = pose::refine_depth(cube, cube, {start}, kK, hidden, o, 1)[0];
  // it stays at the cube (a third of it seen: ICP gains little), no nearer than the start
  const double start_error = (start.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm();
  EXPECT_LE((bounded.T_cam_obj.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm(), start_error);
}

TEST(DepthRefine, ModelPointsAreOnTheSurfaceAndSpreadDownToTheLimit) {
  const render::Renderer cube(test::colored_cube(200, 200, 200));
  const Eigen::Matrix4d T = at_pose(0.0, 0.0, 0.8, 0.7);
  const auto all = pose::visible_model_points(cube, T, kK, kW, kH, cv::Mat(), 0.01, 1000000);
  const auto few = pose::visible_model_points(cube, T, kK, kW, kH, cv::Mat(), 0.01, 300);
  ASSERT_GT(all.rows(), 1000);
  ASSERT_EQ(few.rows(), 300);
  EXPECT_EQ(few.row(0), all.row(0));
  EXPECT_EQ(few.row(299), all.row(all.rows() - 1));
  for (Eigen::Index i = 0; i < all.rows(); ++i) {
    EXPECT_NEAR(all.row(i).cwiseAbs().maxCoeff(), 0.05, 1e-4) << i;  // on a face of the cube
  }
}

TEST(DepthRefine, DepthShareCountsAgreeingUnoccludedPixels) {
  const render::Renderer cube(test::colored_cube(200, 200, 200));
  const Eigen::Matrix4d T = at_pose(0.0, 0.0, 1.0, 0.4);
  render::RenderOptions ro;
  ro.width = kW;
  ro.height = kH;
  ro.color = false;
  ro.normals = false;
  const render::RenderResult r = cube.render(T, render::intrinsics_from_matrix(kK), ro);
  EXPECT_NEAR(pose::depth_share(r, scene_depth(cube, T, 1.5), 0.01, 0.25), 1.0, 1e-9);
  EXPECT_EQ(pose::depth_share(r, cv::Mat(kH, kW, CV_16UC1, cv::Scalar(1500.0)), 0.01, 0.25), 0.0);  // wall behind
  // everything hidden by a plate in front: no support, and the denominator is a quarter of the pixels
  EXPECT_EQ(pose::depth_share(r, cv::Mat(kH, kW, CV_16UC1, cv::Scalar(500.0)), 0.01, 0.25), 0.0);
  EXPECT_EQ(pose::depth_share(render::RenderResult{}, scene_depth(cube, T, 1.5), 0.01, 0.25), 0.0);
}

TEST(DepthRefine, ResultsDoNotDependOnTheThreadCount) {
  const render::Renderer cube(test::colored_cube(200, 200, 200));
  const cv::Mat depth = scene_depth(cube, at_pose(0.0, 0.0, 0.9, 0.4), 1.3);
  std::vector<Eigen::Matrix4d> starts;
  for (int i = 0; i < 12; ++i)
    starts.push_back(at_pose(0.003 * (i % 4), -0.002 * (i % 3), 0.9 + 0.004 * i, 0.4 + 0.01 * i));
  const auto one = pose::refine_depth(cube, cube, starts, kK, depth, options(), 1);
  const auto two = pose::refine_depth(cube, cube, starts, kK, depth, options(), 2);
  ASSERT_EQ(one.size(), starts.size());
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].T_cam_obj, two[i].T_cam_obj) << i;
    EXPECT_EQ(one[i].depth_fraction, two[i].depth_fraction) << i;
    EXPECT_EQ(one[i].icp_accepted, two[i].icp_accepted) << i;
  }
  EXPECT_TRUE(pose::refine_depth(cube, cube, {}, kK, depth, options(), 2).empty());
}

TEST(DepthRefine, AnObjectOutOfViewKeepsItsPoseWithoutAgreement) {
  const render::Renderer cube(test::colored_cube(200, 200, 200));
  const cv::Mat depth = scene_depth(cube, at_pose(0.0, 0.0, 0.9, 0.4), 1.3);
  const Eigen::Matrix4d away = at_pose(5.0, 0.0, 0.9, 0.4);  // projects far outside the image
  const auto r = pose::refine_depth(cube, cube, {away}, kK, depth, options(), 1)[0];
  EXPECT_EQ(r.T_cam_obj, away);
  EXPECT_FALSE(r.icp_accepted);
  EXPECT_EQ(r.depth_fraction, 0.0);
}

TEST(DepthRefine, BadOptionsAndInputsAreNamed) {
  const render::Renderer cube(test::colored_cube(200, 200, 200));
  const cv::Mat depth = scene_depth(cube, at_pose(0.0, 0.0, 0.9, 0.4), 1.3);
  auto expect_named = [&](DepthRefineOptions o, const std::string& name) {
    try {
      pose::refine_depth(cube, cube, {at_pose(0.0, 0.0, 0.9, 0.4)}, kK, depth, o, 1);
      ADD_FAILURE() << name << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(name + ":", 0), 0u) << e.what();
    }
  };
  DepthRefineOptions o = options();
  o.tolerance = -0.01;
  expect_named(o, "tolerance");
  o = options();
  o.gate = std::nan("");
  expect_named(o, "gate");
  o = options();
  o.gate_schedule = {};
  expect_named(o, "gate_schedule");
  o.gate_schedule = {1.0, 0.0};
  expect_named(o, "gate_schedule");
  o = options();
  o.model_points = 5;
  expect_named(o, "model_points");
  o = options();
  o.window = 11;
  expect_named(o, "window");
  o = options();
  o.max_iterations = 0;
  expect_named(o, "max_iterations");
  o = options();
  o.max_turn_rad = 0.0;
  expect_named(o, "max_turn_rad");
  o = options();
  o.ray_shift_iterations = -1;
  expect_named(o, "ray_shift_iterations");
  o = options();
  o.min_visible_share = 1.5;
  expect_named(o, "min_visible_share");
  o = options();
  o.max_ray_shift = 0.0;
  expect_named(o, "max_ray_shift");
  EXPECT_THROW(pose::refine_depth(cube, cube, {at_pose(0, 0, 0.9, 0)}, kK, cv::Mat(), options(), 1),
               std::invalid_argument);
  EXPECT_THROW(pose::refine_depth(cube, cube, {at_pose(0, 0, 0.9, 0)}, kK, cv::Mat(kH, kW, CV_32FC1), options(), 1),
               std::invalid_argument);
  Eigen::Matrix4d nan_pose = at_pose(0, 0, 0.9, 0);
  nan_pose(0, 3) = std::nan("");
  EXPECT_THROW(pose::refine_depth(cube, cube, {nan_pose}, kK, depth, options(), 1), std::invalid_argument);
  EXPECT_THROW(pose::visible_model_points(cube, at_pose(0, 0, 0.9, 0), kK, kW, kH, cv::Mat(10, 10, CV_16UC1), 0.01, 10),
               std::invalid_argument);
}
