// Acceptance on real scans: the Stanford bunny pair bun045 -> bun000 and PCL's bun0 / bun4.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "bunny_fixture.hpp"
#include "icp/icp.hpp"
#include "icp/kdtree.hpp"
#include "icp/point_ops.hpp"

namespace posemotion::test {
namespace {

icp::Points transform(const icp::Points& P, const Eigen::Matrix4d& T) {
  icp::Points out = (P * T.topLeftCorner<3, 3>().transpose()).rowwise() +
                    T.topRightCorner<3, 1>().transpose();
  return out;
}

TEST(BunnyGroundTruth, ConfConventionAlignsScans) {
  // The convention x' = R^T x + t puts most of bun045 within 2 mm of bun000; the
  // other reading (x' = R x + t) does not. This pins the ground truth the tests use.
  const icp::Points target = load_points("bun000.ply");
  const icp::Points source = load_points("bun045.ply");
  const icp::KdTree tree(target);
  auto fraction_within = [&](const Eigen::Matrix4d& T) {
    const icp::Points moved = transform(source, T);
    int close = 0;
    for (Eigen::Index i = 0; i < moved.rows(); ++i) {
      double d2;
      if (tree.nearest(moved.row(i).transpose(), 0.002 * 0.002, &d2) >= 0) ++close;
    }
    return static_cast<double>(close) / moved.rows();
  };
  const Eigen::Matrix4d T_gt = T_common_scan("bun000.ply").inverse() * T_common_scan("bun045.ply");
  EXPECT_GT(fraction_within(T_gt), 0.9);
  Eigen::Matrix4d T_other = T_gt;
  T_other.topLeftCorner<3, 3>().transposeInPlace();
  EXPECT_LT(fraction_within(T_other), 0.5);
}

TEST(BunnyIcp, Bun045OntoBun000FromTenDegreesAndOneCentimetre) {
  const icp::Points target = load_points("bun000.ply");
  const icp::Points source = load_points("bun045.ply");
  const Eigen::Matrix4d T_gt = T_common_scan("bun000.ply").inverse() * T_common_scan("bun045.ply");
  const Eigen::Vector3d c = transform(source, T_gt).colwise().mean().transpose();
  const icp::Points target_normals =
      icp::estimate_normals_knn(target, 20, Eigen::Vector3d::Zero());
  icp::IcpOptions options;
  options.method = icp::IcpMethod::kPointToPlane;
  options.max_iterations = 50;
  options.max_distance = 0.01;
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix4d T_init = perturb(T_gt, c, 10.0 * M_PI / 180.0, 0.01, rng);
    const icp::IcpResult r = icp::icp(source, target, T_init, options, nullptr, &target_normals);
    EXPECT_LT(rotation_error_deg(r.T_target_source, T_gt), 0.25) << "trial " << trial;
    EXPECT_LT(translation_error(r.T_target_source, T_gt), 0.0005) << "trial " << trial;
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_GT(r.fitness, 0.8);
    EXPECT_LT(r.rmse, 0.002);
  }
}

TEST(BunnyIcp, PclPairBun0ToBun4) {
  // bun0_to_bun4_groundtruth.txt maps bun0 points onto bun4 (checked below: it brings
  // bun0 to within a millimetre of bun4, its inverse does not), so it is T_bun4_bun0.
  const icp::Points bun0 = load_points("bun0.pcd");
  const icp::Points bun4 = load_points("bun4.pcd");
  const Eigen::Matrix4d T_gt = read_matrix4("bun0_to_bun4_groundtruth.txt");
  const icp::KdTree tree(bun4);
  auto median_distance = [&](const Eigen::Matrix4d& T) {
    const icp::Points moved = transform(bun0, T);
    std::vector<double> d;
    for (Eigen::Index i = 0; i < moved.rows(); ++i) {
      double d2 = 0.0;
      tree.nearest(moved.row(i).transpose(), 1.0, &d2);
      d.push_back(std::sqrt(d2));
    }
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2];
  };
  EXPECT_LT(median_distance(T_gt), 0.002);
  EXPECT_GT(median_distance(T_gt.inverse()), 0.005);

  const Eigen::Vector3d c = transform(bun0, T_gt).colwise().mean().transpose();
  icp::IcpOptions options;
  options.max_iterations = 50;
  options.max_distance = 0.01;
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix4d T_init = perturb(T_gt, c, 10.0 * M_PI / 180.0, 0.01, rng);
    const icp::IcpResult r = icp::icp(bun0, bun4, T_init, options);
    EXPECT_LT(rotation_error_deg(r.T_target_source, T_gt), 0.25) << "trial " << trial;
    EXPECT_LT(translation_error(r.T_target_source, T_gt), 0.0005) << "trial " << trial;
  }
}

}  // namespace
}  // namespace posemotion::test
