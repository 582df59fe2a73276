// The feature-depth check: origin depth by eq. 3.26 and the windowed agreement.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "pose/feature_depth.hpp"

using posemotion::pose::feature_depth_check;

namespace {
// The definition, written out: every feature, every window pixel.
double reference_fraction(const cv::Mat& depth, const std::vector<cv::Point2d>& xy, const std::vector<double>& fd,
                          double shift, double tol, int r) {
  int met = 0;
  for (size_t i = 0; i < xy.size(); ++i) {
    bool ok = false;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int x = static_cast<int>(std::nearbyint(xy[i].x)) + dx,
                  y = static_cast<int>(std::nearbyint(xy[i].y)) + dy;
        if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) continue;
        const double z = depth.at<uint16_t>(y, x);
        ok = ok || (z > 0 && std::abs(z - (fd[i] + shift)) <= tol);
      }
    met += ok;
  }
  return static_cast<double>(met) / static_cast<double>(xy.size());
}
}  // namespace

TEST(FeatureDepth, APlaneMovedBackIsFoundAndEveryFeatureAgrees) {
  cv::Mat depth(60, 80, CV_16U, cv::Scalar(1000));  // a wall at 1 m
  std::vector<cv::Point2d> xy;
  std::vector<double> fd;
  for (int i = 0; i < 30; ++i) {
    xy.emplace_back(10 + 2 * i, 20 + i % 7);
    fd.push_back(800.0 + (i % 5));  // the features lay 0-4 mm around 0.8 m at training
  }
  // trained with the origin at 0.79 m: the scene's origin is 200 mm further away
  const auto c = feature_depth_check(depth, xy, fd, 790.0, 10.0, 2);
  EXPECT_NEAR(c.z, 0.990 - 0.002, 0.0021);
  EXPECT_DOUBLE_EQ(c.fraction, 1.0);
}

TEST(FeatureDepth, EqualsTheWrittenOutDefinitionOnRandomScenes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-4.0, 84.0);
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat depth(60, 80, CV_16U);
    cv::randu(depth, 900, 1100);
    for (int k = 0; k < 300; ++k) depth.at<uint16_t>(static_cast<int>(rng() % 60), static_cast<int>(rng() % 80)) = 0;
    std::vector<cv::Point2d> xy;
    std::vector<double> fd;
    for (int i = 0; i < 40; ++i) {
      xy.emplace_back(pos(rng), 0.75 * pos(rng));
      fd.push_back(950.0 + static_cast<double>(rng() % 100));
    }
    const double tol = 5.0 + trial;
    const int r = trial % 3;
    const auto c = feature_depth_check(depth, xy, fd, 1000.0, tol, r);
    ASSERT_TRUE(std::isfinite(c.z)) << trial;
    const double shift = 1000.0 * c.z - 1000.0;
    EXPECT_DOUBLE_EQ(c.fraction, reference_fraction(depth, xy, fd, shift, tol, r)) << trial;
  }
}

TEST(FeatureDepth, NoDepthUnderTheFeaturesGivesNaNAndBadArgumentsAreNamed) {
  const cv::Mat empty(40, 40, CV_16U, cv::Scalar(0));
  const std::vector<cv::Point2d> xy = {{5, 5}, {200, 5}, {-3, 7}, {1e300, 0}};
  const std::vector<double> fd = {800, 800, 800, 800};
  const auto c = feature_depth_check(empty, xy, fd, 800.0, 10.0, 2);
  EXPECT_TRUE(std::isnan(c.z));
  EXPECT_EQ(c.fraction, 0.0);
  auto message = [&](auto f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(message([&] { feature_depth_check(empty, xy, {800.0}, 800.0, 10.0, 2); }).rfind("feature_depth_mm:", 0),
            0u);
  EXPECT_EQ(message([&] { feature_depth_check(empty, xy, fd, 800.0, 0.0, 2); }).rfind("tolerance_mm:", 0), 0u);
  EXPECT_EQ(message([&] { feature_depth_check(empty, xy, fd, 800.0, 10.0, -1); }).rfind("window:", 0), 0u);
  EXPECT_EQ(message([&] { feature_depth_check(cv::Mat(4, 4, CV_32F), xy, fd, 800.0, 10.0, 2); }).rfind("depth:", 0),
            0u);
}
