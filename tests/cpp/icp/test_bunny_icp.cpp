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
  // Direction: bun0_to_bun4_groundtruth.txt maps bun0 points onto bun4 (checked below:
  // it brings bun0 within a few mm of bun4 at a 6 mm point spacing, its inverse does
  // not), so it is T_bun4_bun0. bun0 and bun4 are ~400-point subsamples of bun000 and
  // bun045 in their scan frames, so bun.conf gives a better truth, T_bun045_bun000; the
  // file's matrix (a rounded rotation about y) is 0.78 deg / 0.5 mm away from it. On
  // these sparse clouds every ICP variant we tried settles 0.3-0.6 deg from the bun.conf
  // pose (the 0.25 deg criterion holds only on the full scans, test above). What we
  // require here: all starts reach the same pose, within 0.5 deg / 1 mm of bun.conf and
  // 1.5 deg / 1.5 mm of the file.
  const icp::Points bun0 = load_points("bun0.pcd");
  const icp::Points bun4 = load_points("bun4.pcd");
  const Eigen::Matrix4d T_file = read_matrix4("bun0_to_bun4_groundtruth.txt");
  const Eigen::Matrix4d T_conf = T_common_scan("bun045.ply").inverse() * T_common_scan("bun000.ply");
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
  EXPECT_LT(median_distance(T_file), 0.004);
  EXPECT_GT(median_distance(T_file.inverse()), 0.02);
  EXPECT_LT(rotation_error_deg(T_file, T_conf), 1.0);

  const Eigen::Vector3d c = transform(bun0, T_file).colwise().mean().transpose();
  icp::IcpOptions options;
  options.method = icp::IcpMethod::kSymmetric;
  options.max_iterations = 50;
  options.max_distance = 0.01;
  options.normal_neighbours = 10;
  std::mt19937 rng(11);
  std::vector<Eigen::Matrix4d> results;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix4d T_init = perturb(T_file, c, 10.0 * M_PI / 180.0, 0.01, rng);
    const icp::IcpResult r = icp::icp(bun0, bun4, T_init, options);
    EXPECT_LT(rotation_error_deg(r.T_target_source, T_conf), 0.5) << "trial " << trial;
    EXPECT_LT(translation_error(r.T_target_source, T_conf), 0.001) << "trial " << trial;
    EXPECT_LT(rotation_error_deg(r.T_target_source, T_file), 1.5) << "trial " << trial;
    EXPECT_LT(translation_error(r.T_target_source, T_file), 0.0015) << "trial " << trial;
    results.push_back(r.T_target_source);
  }
  for (const auto& T : results) {
    EXPECT_LT(rotation_error_deg(T, results[0]), 0.05);
    EXPECT_LT(translation_error(T, results[0]), 5e-5);
  }
}

}  // namespace
}  // namespace posemotion::test
