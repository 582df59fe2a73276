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

namespace {
// The straightforward windowed computation in doubles (the original definition): the
// integer routes must reproduce it exactly.
double reference_angle(const cv::Mat& img, cv::Point p, double min_magnitude) {
  const double k[5] = {1.0 / 16, 4.0 / 16, 6.0 / 16, 4.0 / 16, 1.0 / 16};
  double sm[3][3][3];
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      for (int c = 0; c < 3; ++c) {
        double acc = 0.0;
        for (int j = -2; j <= 2; ++j)
          for (int i = -2; i <= 2; ++i) acc += k[j + 2] * k[i + 2] * img.at<cv::Vec3b>(p.y + dy + j, p.x + dx + i)[c];
        sm[dy + 1][dx + 1][c] = acc;
      }
  double best = -1, bx = 0, by = 0;
  for (int c = 0; c < 3; ++c) {
    const double gx = (sm[0][2][c] + 2 * sm[1][2][c] + sm[2][2][c]) - (sm[0][0][c] + 2 * sm[1][0][c] + sm[2][0][c]);
    const double gy = (sm[2][0][c] + 2 * sm[2][1][c] + sm[2][2][c]) - (sm[0][0][c] + 2 * sm[0][1][c] + sm[0][2][c]);
    if (gx * gx + gy * gy > best) best = gx * gx + gy * gy, bx = gx, by = gy;
  }
  return best >= min_magnitude * min_magnitude ? std::atan2(by, bx) : std::nan("");
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }
}  // namespace

TEST(GradientAngles, DenseAndWindowedRoutesEqualTheDoubleReferenceBitForBit) {
  using posemotion::pose::gradient_angle_image;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 6; ++trial) {
    const int w = 17 + 13 * trial, h = 11 + 9 * trial;
    cv::Mat img(h, w, CV_8UC3);
    cv::randu(img, 0, 256);
    if (trial % 2) cv::GaussianBlur(img, img, cv::Size(5, 5), 2.0);  // weak gradients too
    const double thr = trial < 3 ? 10.0 : 30.0;
    const cv::Mat dense = gradient_angle_image(img, thr);
    ASSERT_EQ(dense.size(), img.size());
    std::vector<cv::Point> all;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) all.emplace_back(x, y);
    const auto via_dense = gradient_angles_at(img, all, thr);  // many pixels: dense route
    std::vector<cv::Point> few;
    for (int i = 0; i < 20; ++i) few.emplace_back(rng() % w, rng() % h);
    const auto via_windows = gradient_angles_at(img, few, thr);  // few pixels: windowed route
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool in = x >= 3 && y >= 3 && x < w - 3 && y < h - 3;
        const double ref = in ? reference_angle(img, {x, y}, thr) : std::nan("");
        ASSERT_TRUE(same(dense.at<double>(y, x), ref)) << trial << " at " << x << "," << y;
        ASSERT_TRUE(same(via_dense[y * w + x], ref)) << trial << " at " << x << "," << y;
      }
    for (size_t i = 0; i < few.size(); ++i) {
      const cv::Point p = few[i];
      const bool in = p.x >= 3 && p.y >= 3 && p.x < w - 3 && p.y < h - 3;
      EXPECT_TRUE(same(via_windows[i], in ? reference_angle(img, p, thr) : std::nan(""))) << p;
    }
    // A region of interest is the same as the crop of the whole image.
    const cv::Rect roi(2, 1, w / 2, h / 2);
    const cv::Mat part = gradient_angle_image(img, thr, roi);
    for (int y = 0; y < roi.height; ++y)
      for (int x = 0; x < roi.width; ++x) ASSERT_TRUE(same(part.at<double>(y, x), dense.at<double>(y + 1, x + 2)));
  }
}

TEST(GradientAngles, AFrameComputedInBandsEqualsItsTilesComputedAlone) {
  using posemotion::pose::gradient_angle_image;
  cv::Mat img(480, 640, CV_8UC3);  // large enough for the banded (threaded) route
  cv::randu(img, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(5, 5), 1.5);
  const cv::Mat whole = gradient_angle_image(img, 10.0);
  int defined = 0;
  for (int ty = 0; ty < 480; ty += 120)
    for (int tx = 0; tx < 640; tx += 160) {
      const cv::Rect tile(tx, ty, 160, 120);  // small: one band
      const cv::Mat part = gradient_angle_image(img, 10.0, tile);
      for (int y = 0; y < tile.height; ++y)
        for (int x = 0; x < tile.width; ++x) {
          const double a = whole.at<double>(ty + y, tx + x);
          ASSERT_TRUE(same(part.at<double>(y, x), a)) << "at " << tx + x << "," << ty + y;
          defined += std::isnan(a) ? 0 : 1;
        }
    }
  EXPECT_GT(defined, 100000);  // the image has gradients almost everywhere
}

TEST(GradientAngles, RejectsBadRoiAndMagnitude) {
  using posemotion::pose::gradient_angle_image;
  cv::Mat img(20, 30, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_THROW(gradient_angle_image(img, 10.0, cv::Rect(25, 0, 10, 5)), std::invalid_argument);
  EXPECT_THROW(gradient_angle_image(img, 10.0, cv::Rect(0, 0, 0, 5)), std::invalid_argument);
  EXPECT_THROW(gradient_angle_image(img, -1.0), std::invalid_argument);
  EXPECT_THROW(gradient_angle_image(img, std::nan("")), std::invalid_argument);
  EXPECT_THROW(gradient_angles_at(img, {{5, 5}}, std::nan("")), std::invalid_argument);
  const cv::Mat tiny = gradient_angle_image(cv::Mat(5, 5, CV_8UC3, cv::Scalar(1, 2, 3)), 0.0);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 5; ++x) EXPECT_TRUE(std::isnan(tiny.at<double>(y, x)));  // all within the border
}

TEST(InplaneRoll, DoubledVectorsGiveTheAngleEstimateAndTheBandIsTheAngleBand) {
  using posemotion::pose::roll_from_doubled;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-kPi, kPi);
  std::normal_distribution<double> noise(0.0, 0.15);
  for (double theta : {0.0, 0.4, -1.1}) {
    std::vector<double> t, s, c2, s2;
    for (int i = 0; i < 150; ++i) {
      t.push_back(uni(rng));
      s.push_back(t.back() + theta + noise(rng) + (i % 3 ? 0.0 : kPi));
      c2.push_back(std::cos(2 * (s.back() - t.back())));
      s2.push_back(std::sin(2 * (s.back() - t.back())));
    }
    const auto a = estimate_inplane_roll(t, s);
    const auto d = roll_from_doubled(c2.data(), s2.data(), c2.size());
    EXPECT_NEAR(d.theta, a.theta, 1e-12);
    EXPECT_NEAR(d.resultant, a.resultant, 1e-12);
    EXPECT_EQ(d.inliers, a.inliers);
    // The inliers are the pairs whose wrapped difference lies within 22.5 degrees of the
    // coarse mean (the mean of all pairs' doubled vectors).
    double cx = 0, sx = 0;
    for (size_t i = 0; i < c2.size(); ++i) cx += c2[i], sx += s2[i];
    const double centre = 0.5 * std::atan2(sx, cx);
    int expected = 0;
    for (size_t i = 0; i < t.size(); ++i) expected += std::abs(wrap_pi(2 * (s[i] - t[i] - centre)) / 2) <= 0.3927;
    EXPECT_EQ(d.inliers, expected) << theta;
    // A band of pi/2 takes every pair.
    EXPECT_EQ(roll_from_doubled(c2.data(), s2.data(), c2.size(), kPi / 2).inliers, 150);
  }
  EXPECT_THROW(roll_from_doubled(nullptr, nullptr, 0), std::invalid_argument);
  const double one = 1.0, zero = 0.0;
  EXPECT_THROW(roll_from_doubled(&one, &zero, 1, 0.0), std::invalid_argument);
}
