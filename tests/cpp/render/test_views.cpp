// View sampling: counts, elevation bands, the look-at and up conventions, in-plane angles.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>

#include "render/views.hpp"

using namespace posemotion::render;

TEST(Views, IcosphereCountsAndUnitLength) {
  for (int k = 0; k <= 3; ++k) {
    const auto d = icosphere_directions(k);
    EXPECT_EQ(d.size(), static_cast<size_t>(10 * (1 << (2 * k)) + 2));
    for (const auto& v : d) EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    // No duplicates: nearest neighbours are well apart.
    double closest = 10;
    for (size_t i = 0; i < d.size(); ++i)
      for (size_t j = i + 1; j < d.size(); ++j) closest = std::min(closest, (d[i] - d[j]).norm());
    EXPECT_GT(closest, 0.5 / (1 << k));
  }
  EXPECT_THROW(icosphere_directions(-1), std::invalid_argument);
}

TEST(Views, IcosahedronElevationBandsPartitionTheSphere) {
  ViewSpec spec;
  spec.method = "icosahedron";
  spec.subdivisions = 2;
  spec.min_elevation = 0;
  spec.max_elevation = M_PI / 2;
  const size_t upper = sample_views(spec).directions.size();
  spec.min_elevation = -M_PI / 2;
  spec.max_elevation = 0;
  const size_t lower = sample_views(spec).directions.size();
  spec.min_elevation = 0;
  spec.max_elevation = 0;
  const size_t equator = sample_views(spec).directions.size();
  EXPECT_GT(equator, 0u);
  EXPECT_EQ(upper + lower - equator, 162u);
  EXPECT_EQ(upper, lower);  // the icosphere is symmetric under z -> -z
}

TEST(Views, FibonacciStaysInTheBandAndCoversItEvenly) {
  const double lo = 10 * M_PI / 180, hi = 70 * M_PI / 180;
  const auto d = fibonacci_directions(500, lo, hi);
  ASSERT_EQ(d.size(), 500u);
  for (const auto& v : d) {
    EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    EXPECT_GE(std::asin(v.z()), lo);
    EXPECT_LE(std::asin(v.z()), hi);
  }
  // Equal area: the upper half of the band (in z) holds half the points.
  const double zmid = 0.5 * (std::sin(lo) + std::sin(hi));
  int above = 0;
  for (const auto& v : d) above += v.z() > zmid;
  EXPECT_EQ(above, 250);
  // Covering radius over the hemisphere, N = 1000, against the report's cap angle
  // arccos(1 - 1/N) (eq. 3.25, which assumes perfectly uniform caps): the spiral's worst
  // gap is measured at about 1.6 times the cap angle (0.073 vs 0.045 rad).
  const auto h = fibonacci_directions(1000, 0, M_PI / 2);
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d q(g(rng), g(rng), std::abs(g(rng)));
    q.normalize();
    double best = M_PI;
    for (const auto& v : h) best = std::min(best, std::acos(std::clamp(q.dot(v), -1.0, 1.0)));
    worst = std::max(worst, best);
  }
  const double cap = std::acos(1.0 - 1.0 / 1000);
  EXPECT_GT(worst, 1.0 * cap);
  EXPECT_LT(worst, 1.8 * cap);
}

TEST(Views, LookAtPutsTheOriginOnTheAxisAndObjectUpUpwards) {
  for (double elev : {0.0, 0.3, 1.2, -0.7}) {
    for (double azim : {0.0, 1.0, 2.5, -2.0}) {
      const Eigen::Vector3d d(std::cos(elev) * std::cos(azim), std::cos(elev) * std::sin(azim), std::sin(elev));
      const Eigen::Matrix4d T = look_at_origin(0.7 * d, 0.0);
      const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
      EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
      EXPECT_LT((T.topRightCorner<3, 1>() - Eigen::Vector3d(0, 0, 0.7)).norm(), 1e-12);
      // The camera centre maps to the origin of the camera frame.
      EXPECT_LT((R * (0.7 * d) + T.topRightCorner<3, 1>()).norm(), 1e-12);
      // Object +z points up in the image (negative camera y) and has no x component.
      const Eigen::Vector3d up_cam = R * Eigen::Vector3d::UnitZ();
      EXPECT_LT(up_cam.y(), -1e-3);
      EXPECT_NEAR(up_cam.x(), 0.0, 1e-12);
    }
  }
  // Poles: the azimuth-0 limit.
  const Eigen::Matrix4d top = look_at_origin({0, 0, 0.5}, 0.0);
  EXPECT_LT((top.block<1, 3>(1, 0) - Eigen::RowVector3d(1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((top.block<1, 3>(2, 0) - Eigen::RowVector3d(0, 0, -1)).norm(), 1e-12);
  const Eigen::Matrix4d near_top = look_at_origin(0.5 * Eigen::Vector3d(std::cos(1.5707), 0, std::sin(1.5707)), 0.0);
  EXPECT_LT((near_top.topLeftCorner<3, 3>() - top.topLeftCorner<3, 3>()).norm(), 1e-3);
  const Eigen::Matrix4d bottom = look_at_origin({0, 0, -0.5}, 0.0);
  EXPECT_LT((bottom.block<1, 3>(1, 0) - Eigen::RowVector3d(-1, 0, 0)).norm(), 1e-12);
}

TEST(Views, InPlaneRotationTurnsAboutTheOpticalAxis) {
  const Eigen::Vector3d p(0.3, -0.2, 0.4);
  const Eigen::Matrix4d T0 = look_at_origin(p, 0.0), T1 = look_at_origin(p, 0.5);
  const Eigen::Matrix4d Rz = [] {
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return M;
  }();
  EXPECT_LT((T1 - Rz * T0).norm(), 1e-12);
  // An object point on the image's +x axis moves towards +y (down: clockwise) for +angle.
  const Eigen::Vector3d right_obj = T0.topLeftCorner<3, 3>().transpose() * Eigen::Vector3d(0.05, 0, 0) + p;
  const Eigen::Vector4d moved = T1 * right_obj.homogeneous();
  EXPECT_GT(moved.y(), 0.02);
}

TEST(Views, SampleViewsOrderCountsAndErrors) {
  ViewSpec spec;
  spec.n = 20;
  spec.radii = {0.4, 0.6};
  spec.inplane = {-0.2, 0.0, 0.2};
  const ViewSet set = sample_views(spec);
  ASSERT_EQ(set.T_cam_obj.size(), 20u * 2 * 3);
  EXPECT_EQ(set.direction_index[7], 1);
  EXPECT_EQ(set.radius_index[7], 0);
  EXPECT_EQ(set.inplane_index[7], 1);
  EXPECT_NEAR(set.T_cam_obj[9](2, 3), 0.6, 1e-12);
  spec.radii = {-1};
  EXPECT_THROW(sample_views(spec), std::invalid_argument);
  spec.radii = {0.5};
  spec.min_elevation = 1.0;
  spec.max_elevation = 0.5;
  EXPECT_THROW(sample_views(spec), std::invalid_argument);
  spec.min_elevation = 0;
  spec.method = "grid";
  EXPECT_THROW(sample_views(spec), std::invalid_argument);
  spec.method = "fibonacci";
  spec.n = 0;
  EXPECT_THROW(sample_views(spec), std::invalid_argument);
}
