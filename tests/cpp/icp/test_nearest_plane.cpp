#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "icp/nearest.hpp"
#include "icp/plane_fit.hpp"

using namespace posemotion::icp;

TEST(NearestDistances, MatchBruteForceOnRandomPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Points P(700, 3), Q(300, 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) P.row(i) << u(rng), u(rng), u(rng);
  for (Eigen::Index i = 0; i < Q.rows(); ++i) Q.row(i) << u(rng), u(rng), 2.0 * u(rng);
  Q.row(0) = P.row(5);  // an exact hit: distance 0
  for (const int threads : {1, 2}) {
    const Eigen::VectorXd d = nearest_distances(Q, P, threads);
    ASSERT_EQ(d.size(), Q.rows());
    for (Eigen::Index i = 0; i < Q.rows(); ++i) {
      const double brute = (P.rowwise() - Q.row(i)).rowwise().norm().minCoeff();
      EXPECT_NEAR(d(i), brute, 1e-15) << "query " << i;
    }
    EXPECT_EQ(d(0), 0.0);
  }
}

TEST(NearestDistances, EmptySetsAndNonFiniteInput) {
  const Points Q = Points::Ones(4, 3);
  const Eigen::VectorXd d = nearest_distances(Q, Points(0, 3));
  EXPECT_TRUE((d.array() == std::numeric_limits<double>::infinity()).all());
  EXPECT_EQ(nearest_distances(Points(0, 3), Q).size(), 0);
  Points bad = Q;
  bad(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(nearest_distances(bad, Q), std::invalid_argument);
  EXPECT_THROW(nearest_distances(Q, bad), std::invalid_argument);
}

#ifdef POSEMOTION_WITH_PCL
TEST(FitPlane, RecoversASyntheticPlaneWithFortyPercentOutliers) {
  // Plane n.x + d = 0 with n towards the camera (n_z < 0), 1 mm noise; 40 % of the points are
  // uniform in a box around it.
  const Eigen::Vector3d n_true = Eigen::Vector3d(0.2, -0.4, -1.0).normalized();
  const double d_true = 0.8;  // about 0.8 m in front of the camera
  Eigen::Vector3d a = n_true.unitOrthogonal(), b = n_true.cross(a);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::normal_distribution<double> noise(0.0, 0.001);
  const int n_in = 1200, n_out = 800;
  Points P(n_in + n_out, 3);
  for (int i = 0; i < n_in; ++i)
    P.row(i) = (-d_true * n_true + u(rng) * a + u(rng) * b + noise(rng) * n_true).transpose();
  for (int i = n_in; i < n_in + n_out; ++i) P.row(i) = (Eigen::Vector3d(u(rng), u(rng), 0.8 + u(rng))).transpose();
  const auto fit = fit_plane(P, 0.004, 300);
  ASSERT_TRUE(fit.has_value());
  EXPECT_LT(fit->normal.z(), 0.0);
  EXPECT_NEAR(fit->normal.norm(), 1.0, 1e-12);
  EXPECT_GT(fit->normal.dot(n_true), std::cos(0.01));
  EXPECT_NEAR(fit->d, d_true, 2e-3);
  ASSERT_EQ(fit->inliers.size(), static_cast<size_t>(P.rows()));
  int true_in = 0, outliers_in = 0;
  for (int i = 0; i < P.rows(); ++i) {
    const bool in = fit->inliers[static_cast<size_t>(i)] != 0;
    EXPECT_EQ(in, std::abs(P.row(i).dot(fit->normal) + fit->d) <= 0.004);
    (i < n_in ? true_in : outliers_in) += in;
  }
  EXPECT_GT(true_in, 0.99 * n_in);
  EXPECT_LT(outliers_in, 0.05 * n_out);
  // Deterministic: the same answer twice.
  const auto again = fit_plane(P, 0.004, 300);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->normal, fit->normal);
  EXPECT_EQ(again->d, fit->d);
}

TEST(FitPlane, TooFewPointsGiveNoPlaneAndBadArgumentsThrow) {
  EXPECT_FALSE(fit_plane(Points::Random(2, 3), 0.01).has_value());
  EXPECT_THROW(fit_plane(Points::Random(10, 3), 0.0), std::invalid_argument);
  EXPECT_THROW(fit_plane(Points::Random(10, 3), 0.01, 0), std::invalid_argument);
}
#endif
