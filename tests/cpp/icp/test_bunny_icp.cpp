// Acceptance on real scans: the Stanford bunny pair bun045 -> bun000 and PCL's bun0 / bun4.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <utility>
#include <vector>

#include "bunny_fixture.hpp"
#include "icp/icp.hpp"
#include "icp/kdtree.hpp"
#include "icp/point_ops.hpp"

namespace posemotion::test {
namespace {

icp::Points transform(const icp::Points& P, const Eigen::Matrix4d& T) {
  icp::Points out = (P * T.topLeftCorner<3, 3>().transpose()).rowwise() + T.topRightCorner<3, 1>().transpose();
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
  const Eigen::Matrix4d T_gt = T_bun000_bun045();
  EXPECT_GT(fraction_within(T_gt), 0.9);
  Eigen::Matrix4d T_other = T_gt;
  T_other.topLeftCorner<3, 3>().transposeInPlace();
  EXPECT_LT(fraction_within(T_other), 0.5);
}

// Median nearest-neighbour distance (m) of source moved by T to target, and the fraction
// of moved points with a target point within `within` metres.
std::pair<double, double> residuals(const icp::Points& source, const icp::KdTree& target_tree, const Eigen::Matrix4d& T,
                                    double within) {
  const icp::Points moved = transform(source, T);
  std::vector<double> d;
  long close = 0;
  for (Eigen::Index i = 0; i < moved.rows(); ++i) {
    double d2 = 0.0;
    target_tree.nearest(moved.row(i).transpose(), 1.0, &d2);
    d.push_back(std::sqrt(d2));
    close += d.back() < within;
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return {d[d.size() / 2], static_cast<double>(close) / moved.rows()};
}

TEST(BunnyGroundTruth, PclPairFileMatrixIsARoundedApproximationOfTheConfPose) {
  // bun0_to_bun4_groundtruth.txt (T_bun4_bun0: a rotation about y written with six digits)
  // against the bun.conf pose T_bun045_bun000, both applied to the FULL scans bun000 ->
  // bun045 (0.5 mm point spacing), of which bun0 / bun4 are subsamples. Measured:
  // T_conf puts 80 % of bun000 within 0.5 mm of bun045 (median distance ~0.3 mm),
  // T_file only 8 % (median ~0.9 mm): the file's matrix is approximate, so the tests
  // take bun.conf as the truth for the pair (tests/data/README.md).
  const icp::Points full0 = load_points("bun000.ply");
  const icp::Points full45 = load_points("bun045.ply");
  const Eigen::Matrix4d T_file = read_matrix4("bun0_to_bun4_groundtruth.txt");
  const Eigen::Matrix4d T_conf = T_bun045_bun000();
  const icp::KdTree tree(full45);
  const auto [median_file, within_file] = residuals(full0, tree, T_file, 0.0005);
  const auto [median_conf, within_conf] = residuals(full0, tree, T_conf, 0.0005);
  std::printf(
      "full scans bun000 -> bun045: T_file median %.3f mm, %.1f %% within 0.5 mm; "
      "T_conf median %.3f mm, %.1f %% within 0.5 mm; T_file is %.3f deg / %.3f mm from T_conf\n",
      1e3 * median_file, 100 * within_file, 1e3 * median_conf, 100 * within_conf, rotation_error_deg(T_file, T_conf),
      1e3 * translation_error(T_file, T_conf));
  EXPECT_GT(within_conf, 0.7);
  EXPECT_LT(within_file, 0.2);
  EXPECT_LT(median_conf, 0.5 * median_file);
  EXPECT_LT(median_conf, 0.0005);
  EXPECT_GT(rotation_error_deg(T_file, T_conf), 0.5);  // why 0.25 deg "from the file" is not asked
}

TEST(BunnyIcp, Bun045OntoBun000FromTenDegreesAndOneCentimetre) {
  const icp::Points target = load_points("bun000.ply");
  const icp::Points source = load_points("bun045.ply");
  const Eigen::Matrix4d T_gt = T_bun000_bun045();
  const Eigen::Vector3d c = transform(source, T_gt).colwise().mean().transpose();
  const icp::Points target_normals = icp::estimate_normals_knn(target, 20, Eigen::Vector3d::Zero());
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
  // these sparse clouds point-to-plane and symmetric ICP settle 0.3-0.6 deg from the
  // bun.conf pose (generalized ICP reaches 0.25 deg: the gicp test below). What we
  // require of the symmetric objective here: all starts reach the same pose, within
  // 0.5 deg / 1 mm of bun.conf and 1.5 deg / 1.5 mm of the file.
  const icp::Points bun0 = load_points("bun0.pcd");
  const icp::Points bun4 = load_points("bun4.pcd");
  const Eigen::Matrix4d T_file = read_matrix4("bun0_to_bun4_groundtruth.txt");
  const Eigen::Matrix4d T_conf = T_bun045_bun000();
  const icp::KdTree tree(bun4);
  auto median_distance = [&](const Eigen::Matrix4d& T) { return residuals(bun0, tree, T, 0.0).first; };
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

TEST(BunnyIcp, PclPairBun0ToBun4GicpWithinQuarterDegreeOfBunConf) {
  // Issue 7's last acceptance check, against the bun.conf pose (the file's matrix is
  // 0.78 deg off, test above): generalized ICP with covariances from k = 5 neighbours
  // (epsilon 1e-3) reaches 0.25 deg and 0.5 mm from all 5 starts (10 deg, 1 cm); measured
  // 0.224 deg / 0.336 mm, the same pose small_gicp's GICP reaches with k = 5.
  // Limits, measured on this 400-point pair (6 mm spacing; bench_icp.py prints the sweep):
  // the converged pose depends on k. k = 4, 6, 8 also pass (0.16, 0.07, 0.24 deg); k = 7
  // has a second minimum at 0.44 deg that one of bench_icp.py's starts falls into; k = 9
  // ends in a two-state cycle of correspondence sets (converged = false, 0.19 deg);
  // k >= 10 settles 0.3-0.5 deg away (patches wider than the surface stays flat at this
  // spacing). small_gicp behaves identically for k = 5..20 (for k < 5 it falls back to
  // identity covariances). On the full scans k does not matter (0.08 deg for 5, 10, 20).
  const icp::Points bun0 = load_points("bun0.pcd");
  const icp::Points bun4 = load_points("bun4.pcd");
  const Eigen::Matrix4d T_file = read_matrix4("bun0_to_bun4_groundtruth.txt");
  const Eigen::Matrix4d T_conf = T_bun045_bun000();
  const Eigen::Vector3d c = transform(bun0, T_file).colwise().mean().transpose();
  icp::IcpOptions options;
  options.method = icp::IcpMethod::kGicp;
  options.max_iterations = 100;
  options.max_distance = 0.01;
  options.covariance_neighbours = 5;
  options.rotation_tolerance = 1e-8;
  options.translation_tolerance = 1e-8;
  std::mt19937 rng(11);
  std::vector<Eigen::Matrix4d> results;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix4d T_init = perturb(T_file, c, 10.0 * M_PI / 180.0, 0.01, rng);
    const icp::IcpResult r = icp::icp(bun0, bun4, T_init, options);
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_GT(r.fitness, 0.7);
    EXPECT_LT(rotation_error_deg(r.T_target_source, T_conf), 0.25) << "trial " << trial;
    EXPECT_LT(translation_error(r.T_target_source, T_conf), 0.0005) << "trial " << trial;
    results.push_back(r.T_target_source);
  }
  for (const auto& T : results) EXPECT_LT(rotation_error_deg(T, results[0]), 0.01);
}

TEST(BunnyIcp, Bun045OntoBun000GicpFromTenDegreesAndOneCentimetre) {
  const icp::Points target = load_points("bun000.ply");
  const icp::Points source = load_points("bun045.ply");
  const Eigen::Matrix4d T_gt = T_bun000_bun045();
  const Eigen::Vector3d c = transform(source, T_gt).colwise().mean().transpose();
  icp::IcpOptions options;
  options.method = icp::IcpMethod::kGicp;
  options.max_iterations = 50;
  options.max_distance = 0.01;
  const icp::Covariances cs = icp::estimate_covariances_knn(source, 20);
  const icp::Covariances ct = icp::estimate_covariances_knn(target, 20);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix4d T_init = perturb(T_gt, c, 10.0 * M_PI / 180.0, 0.01, rng);
    const icp::IcpResult r = icp::icp(source, target, T_init, options, nullptr, nullptr, &cs, &ct);
    EXPECT_LT(rotation_error_deg(r.T_target_source, T_gt), 0.25) << "trial " << trial;
    EXPECT_LT(translation_error(r.T_target_source, T_gt), 0.0005) << "trial " << trial;
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_GT(r.fitness, 0.8);
  }
}

}  // namespace
}  // namespace posemotion::test
