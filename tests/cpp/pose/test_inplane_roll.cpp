#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#include "pose/inplane_roll.hpp"

using posemotion::pose::estimate_inplane_roll;
using posemotion::pose::gradient_angles_at;

namespace {
constexpr double kPi = 3.14159265358979323846;
double wrap_pi(double a) { return std::remainder(a, kPi); }
}  // namespace

TEST(InplaneRoll, RecoversRollFromNoisyPairsWithOutliersAndSignFlips) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-kPi, kPi);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (double theta : {0.0, 0.05, -0.19, 0.3, -0.7, 1.2}) {
    std::vector<double> t, s;
    for (int i = 0; i < 200; ++i) {
      const double a = uni(rng);
      t.push_back(a);
      // Gradient orientations are defined modulo pi: flip half of them.
      double b = a + theta + noise(rng) + ((i % 2) ? kPi : 0.0);
      if (i % 10 == 0) b = uni(rng);  // 10 % outliers
      s.push_back(b);
    }
    const auto r = estimate_inplane_roll(t, s);
    EXPECT_NEAR(wrap_pi(2 * (r.theta - theta)) / 2, 0.0, 0.01) << "theta " << theta;
    EXPECT_GT(r.inliers, 170);
    EXPECT_GT(r.resultant, 0.9);
  }
}

TEST(InplaneRoll, RejectsMismatchedAndAllNaNInput) {
  EXPECT_THROW(estimate_inplane_roll({0.1, 0.2}, {0.1}), std::invalid_argument);
  EXPECT_THROW(estimate_inplane_roll({0.1}, {std::nan("")}), std::invalid_argument);
}

TEST(InplaneRoll, GradientAngleOfRotatedEdgesTurnsWithTheImage) {
  // A bright disc-free test pattern: a square rotated by phi, drawn anti-aliased on a
  // 4x supersampled canvas; the gradient orientation on its edges must follow phi.
  auto draw = [](double phi) {
    cv::Mat big(800, 800, CV_8UC3, cv::Scalar(30, 30, 30));
    std::vector<cv::Point> poly;
    for (int k = 0; k < 4; ++k) {
      const double a = phi + kPi / 4 + k * kPi / 2;
      poly.emplace_back(cvRound(400 + 360 * std::cos(a)), cvRound(400 + 360 * std::sin(a)));
    }
    cv::fillConvexPoly(big, poly, cv::Scalar(200, 180, 160), cv::LINE_AA);
    cv::Mat small;
    cv::resize(big, small, cv::Size(200, 200), 0, 0, cv::INTER_AREA);
    return small;
  };
  for (double phi : {0.0, 0.2, -0.35}) {
    const cv::Mat img = draw(phi);
    // Midpoint of the edge whose outward normal points at angle phi: the vertices sit at
    // radius 90 px (small image), so the edge is 90 cos(pi/4) from the centre.
    const double apothem = 90.0 * std::cos(kPi / 4);
    const cv::Point p(cvRound(100 + apothem * std::cos(phi)), cvRound(100 + apothem * std::sin(phi)));
    const auto angles = gradient_angles_at(img, {p});
    ASSERT_TRUE(std::isfinite(angles[0])) << "no gradient at " << p;
    // The gradient points from bright (inside) to dark (outside) or back: orientation mod pi.
    EXPECT_NEAR(std::abs(wrap_pi(2 * (angles[0] - phi)) / 2), 0.0, 0.03) << "phi " << phi;
  }
}

TEST(InplaneRoll, GradientAnglesAreNaNOutsideAndOnFlatRegions) {
  cv::Mat flat(50, 50, CV_8UC3, cv::Scalar(100, 100, 100));
  const auto a = gradient_angles_at(flat, {{25, 25}, {0, 0}, {49, 10}, {-3, 5}});
  for (double v : a) EXPECT_TRUE(std::isnan(v));
  cv::Mat gray(10, 10, CV_8UC1);
  EXPECT_THROW(gradient_angles_at(gray, {{5, 5}}), std::invalid_argument);
}
