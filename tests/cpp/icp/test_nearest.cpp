#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "icp/nearest.hpp"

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
