// Unit tests of the icp component: helpers, honest convergence flags, determinism,
// projective association and bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <stdexcept>

#include <algorithm>
#include "bunny_fixture.hpp"
#include "icp/icp.hpp"
#include "icp/kdtree.hpp"
#include "icp/point_ops.hpp"

namespace posemotion::test {
namespace {

Eigen::Matrix3d kinect_K() {
  Eigen::Matrix3d K;
  K << 525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0;
  return K;
}

icp::Points bunny_small() { return icp::voxel_downsample(load_points("bun000.ply"), 0.003); }

// Z-buffered depth image (float metres) of points seen through K, each point splatted
// over (2 r + 1)^2 pixels so that the surface has no holes between samples.
cv::Mat render_depth(const icp::Points& P, const Eigen::Matrix3d& K, int H, int W, int r) {
  cv::Mat depth(H, W, CV_32F, cv::Scalar(0.0f));
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double z = P(i, 2);
    const int u0 = static_cast<int>(std::lround(K(0, 0) * P(i, 0) / z + K(0, 2)));
    const int v0 = static_cast<int>(std::lround(K(1, 1) * P(i, 1) / z + K(1, 2)));
    for (int v = v0 - r; v <= v0 + r; ++v) {
      for (int u = u0 - r; u <= u0 + r; ++u) {
        if (u < 0 || v < 0 || u >= W || v >= H) continue;
        float& d = depth.at<float>(v, u);
        if (d == 0.0f || z < d) d = static_cast<float>(z);
      }
    }
  }
  return depth;
}

// The bunny centred on its mean (object frame), turned half a turn about x and moved to
// `t` metres in the camera frame, and the 640 x 480 depth image the Kinect camera takes.
struct SeenBunny {
  icp::Points obj;
  Eigen::Matrix4d T_cam_obj;
  cv::Mat depth;
};

SeenBunny seen_bunny(const Eigen::Vector3d& t) {
  SeenBunny b;
  b.obj = bunny_small();
  b.obj = b.obj.rowwise() - b.obj.colwise().mean();
  b.T_cam_obj = Eigen::Matrix4d::Identity();
  b.T_cam_obj.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  b.T_cam_obj.topRightCorner<3, 1>() = t;
  const icp::Points cam = (b.obj * b.T_cam_obj.topLeftCorner<3, 3>().transpose()).rowwise() + t.transpose();
  b.depth = render_depth(cam, kinect_K(), 480, 640, 2);
  return b;
}

TEST(DepthToPoints, BackProjectsThroughK) {
  cv::Mat depth(4, 5, CV_16U, cv::Scalar(0));
  depth.at<uint16_t>(1, 2) = 1000;
  depth.at<uint16_t>(3, 4) = 2500;
  Eigen::Matrix3d K;
  K << 100.0, 0.0, 2.0, 0.0, 200.0, 1.0, 0.0, 0.0, 1.0;
  const icp::Points P = icp::depth_to_points(depth, K, 0.001, false);
  ASSERT_EQ(P.rows(), 2);
  EXPECT_NEAR(P(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(P(0, 2), 1.0, 1e-12);
  EXPECT_NEAR(P(1, 0), (4 - 2) * 2.5 / 100.0, 1e-12);
  EXPECT_NEAR(P(1, 1), (3 - 1) * 2.5 / 200.0, 1e-12);
  const icp::Points O = icp::depth_to_points(depth, K, 0.001, true);
  ASSERT_EQ(O.rows(), 20);
  EXPECT_TRUE(std::isnan(O(0, 0)));
  EXPECT_NEAR(O(1 * 5 + 2, 2), 1.0, 1e-12);
}

TEST(Normals, PlaneGivesItsNormalFacingTheViewpoint) {
  // A tilted plane z = 1 + 0.5 x seen from the origin: normal (-0.5, 0, 1)/|.| up to sign,
  // flipped towards the origin, i.e. with negative z.
  icp::Points P(400, 3);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) P.row(i * 20 + j) << 0.01 * i, 0.01 * j, 1.0 + 0.005 * i;
  const icp::Points N = icp::estimate_normals_knn(P, 10, Eigen::Vector3d::Zero());
  const Eigen::Vector3d expected = -Eigen::Vector3d(-0.5, 0.0, 1.0).normalized();
  for (Eigen::Index i = 0; i < N.rows(); ++i) EXPECT_NEAR(N.row(i).dot(expected), 1.0, 1e-9);

  cv::Mat depth(30, 40, CV_32F);
  const Eigen::Matrix3d K = kinect_K();
  for (int v = 0; v < 30; ++v)
    for (int u = 0; u < 40; ++u) depth.at<float>(v, u) = 1.0f;
  depth.at<float>(10, 10) = 0.0f;  // a hole
  const icp::Points O = icp::depth_to_points(depth, K, 1.0, true);
  const icp::Points NO = icp::estimate_normals_organized(O, 30, 40, Eigen::Vector3d::Zero(), 0.05);
  EXPECT_NEAR(NO(5 * 40 + 5, 2), -1.0, 1e-9);
  EXPECT_TRUE(std::isnan(NO(10 * 40 + 11, 0)));  // next to the hole
  EXPECT_TRUE(std::isnan(NO(0, 0)));             // border
}

TEST(VoxelDownsample, AveragesPerVoxel) {
  icp::Points P(4, 3);
  P << 0.01, 0.01, 0.01, 0.03, 0.03, 0.03, 0.15, 0.0, 0.0, 0.17, 0.0, 0.0;
  const icp::Points D = icp::voxel_downsample(P, 0.1);
  ASSERT_EQ(D.rows(), 2);
  EXPECT_NEAR(D(0, 0), 0.02, 1e-12);
  EXPECT_NEAR(D(1, 0), 0.16, 1e-12);
  EXPECT_THROW(icp::voxel_downsample(P, 0.0), std::invalid_argument);
}

TEST(Icp, ConvergedOnlyWhenUpdateIsBelowTolerances) {
  const icp::Points target = bunny_small();
  Eigen::Matrix4d T_true = Eigen::Matrix4d::Identity();
  T_true.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_true(0, 3) = 0.005;
  const icp::Points source =
      ((target.rowwise() - T_true.topRightCorner<3, 1>().transpose()) * T_true.topLeftCorner<3, 3>());
  icp::IcpOptions o;
  o.max_iterations = 2;
  icp::IcpResult r = icp::icp(source, target, Eigen::Matrix4d::Identity(), o);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.reason, "max_iterations reached");
  EXPECT_EQ(r.iterations, 2);
  o.max_iterations = 50;
  for (auto method : {icp::IcpMethod::kPointToPoint, icp::IcpMethod::kPointToPlane, icp::IcpMethod::kSymmetric}) {
    o.method = method;
    r = icp::icp(source, target, Eigen::Matrix4d::Identity(), o);
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_LT(rotation_error_deg(r.T_target_source, T_true), 1e-3);
    EXPECT_LT(translation_error(r.T_target_source, T_true), 1e-5);
    EXPECT_NEAR(r.fitness, 1.0, 1e-12);
    EXPECT_LT(r.rmse, 1e-5);
  }
  // Robust kernels keep the exact solution on outlier-free data.
  o.method = icp::IcpMethod::kPointToPlane;
  for (auto kernel : {icp::RobustKernel::kHuber, icp::RobustKernel::kTukey, icp::RobustKernel::kCauchy}) {
    o.kernel = kernel;
    o.kernel_scale = 0.005;
    r = icp::icp(source, target, Eigen::Matrix4d::Identity(), o);
    EXPECT_LT(rotation_error_deg(r.T_target_source, T_true), 1e-3);
  }
}

TEST(Icp, TooFewCorrespondencesIsReportedNotThrown) {
  const icp::Points target = bunny_small();
  Eigen::Matrix4d far = Eigen::Matrix4d::Identity();
  far(0, 3) = 1.0;  // 1 m away, 2 cm cut
  const icp::IcpResult r = icp::icp(target, target, far, icp::IcpOptions{});
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.reason.rfind("too few correspondences (0 < 10)", 0), 0u) << r.reason;
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.fitness, 0.0);
}

TEST(Icp, ResultDoesNotDependOnThreadCount) {
  const icp::Points target = bunny_small();
  const icp::Points source = icp::voxel_downsample(load_points("bun045.ply"), 0.003);
  const Eigen::Matrix4d T_gt = T_bun000_bun045();
  icp::IcpOptions o;
  o.max_distance = 0.01;
  o.num_threads = 1;
  const icp::IcpResult a = icp::icp(source, target, T_gt, o);
  o.num_threads = 2;
  const icp::IcpResult b = icp::icp(source, target, T_gt, o);
  o.num_threads = 3;
  const icp::IcpResult c = icp::icp(source, target, T_gt, o);
  EXPECT_EQ(a.T_target_source, b.T_target_source);  // bit-identical
  EXPECT_EQ(a.T_target_source, c.T_target_source);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.rmse, c.rmse);
}

TEST(IcpProjective, RecoversThePoseAgainstARenderedDepthImage) {
  // Target: a depth image of the bunny 0.5 m in front of the camera; source: the bunny
  // points in their own frame. Projective ICP must recover T_cam_obj.
  const SeenBunny seen = seen_bunny(Eigen::Vector3d(0.01, -0.02, 0.5));
  const icp::Points& obj = seen.obj;
  const Eigen::Matrix4d& T_cam_obj = seen.T_cam_obj;
  const cv::Mat& depth = seen.depth;
  const Eigen::Matrix3d K = kinect_K();
  // Only the surface the camera sees can match: keep the visible object points.
  std::mt19937 rng(3);
  const Eigen::Matrix4d T_init = perturb(T_cam_obj, T_cam_obj.topRightCorner<3, 1>(), 5.0 * M_PI / 180.0, 0.005, rng);
  icp::IcpOptions o;
  o.max_iterations = 40;
  o.max_distance = 0.02;
  const icp::IcpResult r = icp::icp_projective(obj, depth, K, 1.0, T_init, o, 2);
  EXPECT_LT(rotation_error_deg(r.T_target_source, T_cam_obj), 1.0) << r.reason;
  EXPECT_LT(translation_error(r.T_target_source, T_cam_obj), 0.002) << r.reason;
  EXPECT_GT(r.num_correspondences, 100);
}

TEST(IcpProjective, ReadsOnlyTheRegionTheSourceCanReach) {
  // The region is the source's projected box with a margin; a point behind the camera or a
  // box outside the image gives the whole image.
  const Eigen::Matrix3d K = kinect_K();
  icp::Points square(4, 3);
  square << -0.05, -0.05, 0.0, 0.05, -0.05, 0.0, 0.05, 0.05, 0.0, -0.05, 0.05, 0.0;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(2, 3) = 1.0;
  const cv::Rect r = icp::projective_region(square, K, T, 640, 480, 2);
  const double half = 0.05 * K(0, 0);  // the square's half size in pixels
  EXPECT_LT(r.width, 640);
  EXPECT_LT(r.height, 480);
  EXPECT_LE(r.x, K(0, 2) - half - 32);  // at least 32 px of margin beyond the window
  EXPECT_GE(r.x + r.width, K(0, 2) + half + 32);
  EXPECT_LE(r.y, K(1, 2) - half - 32);
  EXPECT_GT(r.x, 0);
  Eigen::Matrix4d behind = T;
  behind(2, 3) = -1.0;
  EXPECT_EQ(icp::projective_region(square, K, behind, 640, 480, 2), cv::Rect(0, 0, 640, 480));
  Eigen::Matrix4d outside = T;
  outside(0, 3) = 50.0;
  EXPECT_EQ(icp::projective_region(square, K, outside, 640, 480, 2), cv::Rect(0, 0, 640, 480));
}

TEST(IcpProjective, DepthOutsideTheRegionDoesNotChangeTheResult) {
  // Clutter far from the object (beyond the region) must not change the registration.
  const SeenBunny seen = seen_bunny(Eigen::Vector3d(-0.1, 0.0, 0.6));
  const icp::Points& obj = seen.obj;
  const Eigen::Matrix4d& T_cam_obj = seen.T_cam_obj;
  const cv::Mat& depth = seen.depth;
  const Eigen::Matrix3d K = kinect_K();
  cv::Mat cluttered = depth.clone();
  cluttered(cv::Rect(560, 0, 80, 480)).setTo(0.3);  // a wall at the far right edge
  std::mt19937 rng(5);
  const Eigen::Matrix4d T_init = perturb(T_cam_obj, T_cam_obj.topRightCorner<3, 1>(), 4.0 * M_PI / 180.0, 0.004, rng);
  const cv::Rect roi = icp::projective_region(obj, K, T_init, 640, 480, 2);
  ASSERT_LE(roi.x + roi.width, 560);
  icp::IcpOptions o;
  o.max_iterations = 30;
  o.max_distance = 0.02;
  const icp::IcpResult a = icp::icp_projective(obj, depth, K, 1.0, T_init, o, 2);
  const icp::IcpResult b = icp::icp_projective(obj, cluttered, K, 1.0, T_init, o, 2);
  EXPECT_EQ(a.T_target_source, b.T_target_source);
  EXPECT_LT(rotation_error_deg(a.T_target_source, T_cam_obj), 1.0) << a.reason;
}

TEST(IcpProjective, PassesMatchSuccessiveCallsAndSumTheirIterations) {
  // Gates 20, 10 and 5 mm in one call against three calls, each from the previous result:
  // the shared region and normals change nothing while the object stays inside the margin.
  const SeenBunny seen = seen_bunny(Eigen::Vector3d(0.03, 0.01, 0.55));
  const icp::Points& obj = seen.obj;
  const Eigen::Matrix4d& T_cam_obj = seen.T_cam_obj;
  const cv::Mat& depth = seen.depth;
  const Eigen::Matrix3d K = kinect_K();
  std::mt19937 rng(9);
  const Eigen::Matrix4d T_init = perturb(T_cam_obj, T_cam_obj.topRightCorner<3, 1>(), 6.0 * M_PI / 180.0, 0.006, rng);
  icp::IcpOptions o;
  o.max_iterations = 15;
  o.max_distance = 0.02;
  const std::vector<double> passes = {1.0, 0.5, 0.25};
  Eigen::Matrix4d T = T_init;
  int iterations = 0;
  icp::IcpResult last;
  for (double f : passes) {
    icp::IcpOptions p = o;
    p.max_distance = o.max_distance * f;
    last = icp::icp_projective(obj, depth, K, 1.0, T, p, 2);
    T = last.T_target_source;
    iterations += last.iterations;
  }
  const icp::IcpResult joint = icp::icp_projective_passes(obj, depth, K, 1.0, T_init, o, passes, 2);
  EXPECT_LT((joint.T_target_source - last.T_target_source).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(joint.iterations, iterations);
  EXPECT_NEAR(joint.rmse, last.rmse, 1e-12);
  EXPECT_EQ(joint.num_correspondences, last.num_correspondences);
  EXPECT_LT(rotation_error_deg(joint.T_target_source, T_cam_obj), 1.0) << joint.reason;
  // one pass of 1.0 is icp_projective
  const icp::IcpResult one = icp::icp_projective_passes(obj, depth, K, 1.0, T_init, o, {1.0}, 2);
  EXPECT_EQ(one.T_target_source, icp::icp_projective(obj, depth, K, 1.0, T_init, o, 2).T_target_source);
  for (const std::vector<double>& bad : {std::vector<double>{}, {1.0, 0.0}, {-0.5}, {std::nan("")}}) {
    try {
      icp::icp_projective_passes(obj, depth, K, 1.0, T_init, o, bad, 2);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("passes:", 0), 0u) << e.what();
    }
  }
}

TEST(IcpBadInput, ThrowsNamingTheArgument) {
  const icp::Points good = bunny_small();
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  auto message_of = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_EQ(message_of([&] { icp::icp(icp::Points(0, 3), good, I, {}); }).rfind("source:", 0), 0u);
  EXPECT_EQ(message_of([&] { icp::icp(good, icp::Points(0, 3), I, {}); }).rfind("target:", 0), 0u);
  icp::Points nan_points = good;
  nan_points(5, 1) = std::nan("");
  EXPECT_EQ(message_of([&] { icp::icp(nan_points, good, I, {}); }).rfind("source: point 5", 0), 0u);
  icp::IcpOptions o;
  o.max_distance = -1.0;
  EXPECT_EQ(message_of([&] { icp::icp(good, good, I, o); }).rfind("max_distance:", 0), 0u);
  Eigen::Matrix4d bad = I;
  bad(0, 0) = 2.0;
  EXPECT_EQ(message_of([&] { icp::icp(good, good, bad, {}); }).rfind("T_init:", 0), 0u);
  const icp::Points short_normals(3, 3);
  EXPECT_EQ(message_of([&] { icp::icp(good, good, I, {}, nullptr, &short_normals); }).rfind("target_normals:", 0), 0u);
  cv::Mat depth8(10, 10, CV_8U, cv::Scalar(1));
  EXPECT_EQ(message_of([&] { icp::depth_to_points(depth8, kinect_K(), 0.001, false); }).rfind("depth:", 0), 0u);
  Eigen::Matrix3d K0 = kinect_K();
  K0(0, 0) = 0.0;
  cv::Mat depth16(10, 10, CV_16U, cv::Scalar(1));
  EXPECT_EQ(message_of([&] { icp::depth_to_points(depth16, K0, 0.001, false); }).rfind("K:", 0), 0u);
  EXPECT_EQ(message_of([&] { icp::estimate_normals_knn(good, 2, Eigen::Vector3d::Zero()); }).rfind("k:", 0), 0u);
}

TEST(PointCloudIo, ReadsPlyAndPcdAndRejectsCorruptFiles) {
  const auto ply = io::read_point_cloud(bunny_dir() + "bun000.ply");
  EXPECT_EQ(ply.points.rows(), 40256);  // element vertex 40256 in the header
  EXPECT_NEAR(ply.points(0, 0), -0.06325, 1e-9);
  const auto pcd = io::read_point_cloud(bunny_dir() + "bun0.pcd");
  EXPECT_EQ(pcd.points.rows(), 397);
  EXPECT_EQ(pcd.normals.rows(), 397);
  EXPECT_THROW(io::read_point_cloud(bunny_dir() + "bun.conf"), std::invalid_argument);
  EXPECT_THROW(io::read_point_cloud(bunny_dir() + "missing.ply"), std::invalid_argument);
  const std::string corrupt = testing::TempDir() + "corrupt.ply";
  { std::ofstream(corrupt) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n"; }
  EXPECT_THROW(io::read_point_cloud(corrupt), std::invalid_argument);
  const std::string corrupt_pcd = testing::TempDir() + "corrupt.pcd";
  { std::ofstream(corrupt_pcd) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nGARBAGE\n"; }
  EXPECT_THROW(io::read_point_cloud(corrupt_pcd), std::invalid_argument);
}

}  // namespace
}  // namespace posemotion::test

namespace posemotion::test {
namespace {
TEST(KdTree, NearestAndSecondNearestMatchBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  icp::Points P(2000, 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) P.row(i) << u(rng), u(rng), u(rng);
  const icp::KdTree tree(P);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    std::vector<double> d;
    for (Eigen::Index i = 0; i < P.rows(); ++i) d.push_back((P.row(i).transpose() - q).squaredNorm());
    std::vector<double> sorted = d;
    std::sort(sorted.begin(), sorted.end());
    const double cut = 0.01 * 0.01;
    double first, second;
    const Eigen::Index j = tree.nearest_two(q, cut, &first, &second);
    if (sorted[0] < cut) {
      ASSERT_GE(j, 0);
      EXPECT_EQ(d[static_cast<size_t>(j)], sorted[0]);
      EXPECT_EQ(first, sorted[0]);
      EXPECT_EQ(second, std::min(sorted[1], cut));
    } else {
      EXPECT_EQ(j, -1);
    }
    double single;
    EXPECT_EQ(tree.nearest(q, cut, &single), j);
  }
}
}  // namespace
}  // namespace posemotion::test

namespace posemotion::test {
namespace {
TEST(Icp, RobustKernelsResistOutliers) {
  // A fifth of the source points are pushed 8 mm along their normals (inside the 2 cm
  // cut): plain least squares is dragged towards them, Tukey and Cauchy are not.
  const icp::Points target = bunny_small();
  const icp::Points normals = icp::estimate_normals_knn(target, 20, Eigen::Vector3d::Zero());
  icp::Points source = target;
  for (Eigen::Index i = 0; i < source.rows(); i += 5) {
    if (source(i, 0) > target.col(0).mean()) source.row(i) += 0.008 * normals.row(i);  // one side only
  }
  icp::IcpOptions o;
  o.max_iterations = 60;
  const icp::IcpResult plain = icp::icp(source, target, Eigen::Matrix4d::Identity(), o, nullptr, &normals);
  o.kernel_scale = 0.003;
  o.kernel = icp::RobustKernel::kTukey;
  const icp::IcpResult tukey = icp::icp(source, target, Eigen::Matrix4d::Identity(), o, nullptr, &normals);
  o.kernel = icp::RobustKernel::kCauchy;
  const icp::IcpResult cauchy = icp::icp(source, target, Eigen::Matrix4d::Identity(), o, nullptr, &normals);
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  const double plain_err = translation_error(plain.T_target_source, I);
  std::printf("outlier test: plain %.3g m, tukey %.3g m, cauchy %.3g m\n", plain_err,
              translation_error(tukey.T_target_source, I), translation_error(cauchy.T_target_source, I));
  EXPECT_GT(plain_err, 0.0003);
  EXPECT_LT(translation_error(tukey.T_target_source, I), 0.2 * plain_err);
  EXPECT_LT(translation_error(cauchy.T_target_source, I), 0.5 * plain_err);
}
}  // namespace
}  // namespace posemotion::test
