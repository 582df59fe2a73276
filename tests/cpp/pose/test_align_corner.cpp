#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "pose/align_corner.hpp"
#include "pose/gradient_angles.hpp"

namespace {
constexpr double kPi = 3.14159265358979323846;

// A smooth random texture (blurred noise): its orientation changes from pixel to pixel,
// so only the right corner and roll make the sampled orientations agree.
cv::Mat texture() {
  cv::Mat img(200, 200, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 3.0);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  return img;
}

// Uniform noise blurred over a few pixels (160 x 200): orientations defined almost everywhere.
cv::Mat blurred_noise() {
  cv::Mat img(160, 200, CV_8UC3);
  cv::randu(img, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(7, 7), 2.0);
  return img;
}
}  // namespace

TEST(AlignCorner, RecoversShiftAndRollOfARotatedTexture) {
  using namespace posemotion::pose;
  const cv::Mat train_img = texture();
  const cv::Mat train = gradient_angle_image(train_img, 10.0);
  // Features: strong-gradient pixels on a 7-px grid in [70, 130)^2, relative to a box
  // corner at (60, 60); pivot = the box centre (100, 100) in image coordinates.
  std::vector<cv::Point2d> xy;
  std::vector<double> ang;
  for (int y = 70; y < 130; y += 7)
    for (int x = 70; x < 130; x += 7)
      if (std::isfinite(train.at<double>(y, x))) {
        xy.emplace_back(x - 60.0, y - 60.0);
        ang.push_back(train.at<double>(y, x));
      }
  ASSERT_GT(xy.size(), 40u);
  const cv::Point2d pivot(40.0, 40.0);
  // Rolls up to ~5 degrees (the estimator's residual roll; at 7 degrees the six fixed-point
  // steps on this fine texture stop about 1.3 degrees short).
  for (double phi : {0.0, 0.05, -0.08}) {
    // The scene: rolled by phi about (100, 100) (counter-clockwise with y down, as
    // RollEstimate::theta), then moved by (2, -1) px; the match reports the old corner.
    cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(100, 100), -phi * 180.0 / kPi, 1.0);
    M.at<double>(0, 2) += 2.0;
    M.at<double>(1, 2) -= 1.0;
    cv::Mat scene_img;
    cv::warpAffine(train_img, scene_img, M, train_img.size(), cv::INTER_LINEAR);
    const cv::Mat scene = gradient_angle_image(scene_img, 10.0);
    const CornerRoll r = align_corner_and_roll(scene, xy, ang, pivot, cv::Point2d(60, 60), 3);
    EXPECT_EQ(r.corner, cv::Point2d(62, 59)) << phi;
    EXPECT_NEAR(r.roll, phi, 0.02) << phi;
    EXPECT_GT(r.quality, 0.5);
    // Without the corner search the corner stays, and the orientations agree less.
    const CornerRoll fixed = align_corner_and_roll(scene, xy, ang, pivot, cv::Point2d(60, 60), 0);
    EXPECT_EQ(fixed.corner, cv::Point2d(60, 60));
    EXPECT_LT(fixed.quality, r.quality);
  }
}

TEST(AlignCorner, NoOrientationsGivesQualityMinusOneAndBadInputThrows) {
  using namespace posemotion::pose;
  const cv::Mat empty(50, 50, CV_64F, cv::Scalar(std::nan("")));
  const CornerRoll r = align_corner_and_roll(empty, {{1, 1}, {2, 2}, {3, 3}}, {0.1, 0.2, 0.3}, {2, 2}, {5, 5}, 2);
  EXPECT_EQ(r.quality, -1.0);
  EXPECT_EQ(r.corner, cv::Point2d(5, 5));
  EXPECT_THROW(align_corner_and_roll(empty, {{1, 1}}, {0.1, 0.2}, {0, 0}, {0, 0}, 1), std::invalid_argument);
  EXPECT_THROW(align_corner_and_roll(empty, {}, {}, {0, 0}, {0, 0}, 1), std::invalid_argument);
  EXPECT_THROW(align_corner_and_roll(cv::Mat(5, 5, CV_32F), {{1, 1}}, {0.1}, {0, 0}, {0, 0}, 1), std::invalid_argument);
  EXPECT_THROW(align_corner_and_roll(empty, {{1, 1}}, {0.1}, {0, 0}, {0, 0}, -1), std::invalid_argument);
  EXPECT_THROW(align_corner_and_roll(empty, {{1, 1}}, {0.1}, {0, 0}, {std::nan(""), 0}, 1), std::invalid_argument);
}

TEST(AlignCorner, ManyMatchesOnThreadsGiveWhatEachGivesAlone) {
  using namespace posemotion::pose;
  const cv::Mat img = blurred_noise();
  const cv::Mat scene = gradient_angle_image(img, 10.0);
  std::vector<std::vector<cv::Point2d>> xy(12);
  std::vector<std::vector<double>> ang(12);
  std::vector<AlignJob> jobs;
  for (int k = 0; k < 12; ++k) {
    for (int i = 0; i < 30; ++i) {
      xy[k].emplace_back((7 * i + 3 * k) % 40, (11 * i + k) % 40);
      ang[k].push_back(0.1 * i - 0.2 * k);
    }
    jobs.push_back(AlignJob{&xy[k], &ang[k], {20.0, 20.0}, {10.0 * k, 5.0 * k - 20.0}});  // some off the image
  }
  for (int radius : {0, 3}) {
    const auto one = align_corners_and_rolls(scene, jobs, radius, 6, 1);
    const auto two = align_corners_and_rolls(scene, jobs, radius, 6, 2);
    ASSERT_EQ(one.size(), jobs.size());
    for (size_t k = 0; k < jobs.size(); ++k) {
      const CornerRoll alone = align_corner_and_roll(scene, xy[k], ang[k], jobs[k].pivot, jobs[k].corner, radius);
      for (const auto* r : {&one[k], &two[k]}) {
        EXPECT_EQ(r->corner, alone.corner) << k;
        EXPECT_EQ(r->roll, alone.roll) << k;
        EXPECT_EQ(r->quality, alone.quality) << k;
      }
    }
  }
  EXPECT_TRUE(align_corners_and_rolls(scene, {}, 3, 6, 2).empty());
  EXPECT_THROW(align_corners_and_rolls(scene, {AlignJob{}}, 3, 6, 2), std::invalid_argument);
}

TEST(AlignCorner, DoubledAngleImageGivesTheAngleImagesSearch) {
  using namespace posemotion::pose;
  const cv::Mat img = blurred_noise();
  const cv::Mat doubled = gradient_doubled_image(img, 10.0);
  const cv::Mat angles = gradient_angle_image(img, 10.0);
  ASSERT_EQ(doubled.type(), CV_32FC2);
  ASSERT_EQ(doubled.size(), angles.size());
  // The doubled image is (cos 2a, sin 2a) of the angle image, NaN where it is.
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const double a = angles.at<double>(y, x);
      const cv::Vec2f d = doubled.at<cv::Vec2f>(y, x);
      if (!std::isfinite(a)) {
        EXPECT_TRUE(std::isnan(d[0]) && std::isnan(d[1])) << x << "," << y;
        continue;
      }
      EXPECT_NEAR(d[0], std::cos(2 * a), 1e-7);
      EXPECT_NEAR(d[1], std::sin(2 * a), 1e-7);
    }
  }
  // A region of it is the same region of the whole image's.
  const cv::Rect roi(30, 20, 90, 70);
  const cv::Mat part = gradient_doubled_image(img, 10.0, roi);
  for (int y = 0; y < roi.height; ++y)
    for (int x = 0; x < roi.width; ++x) {
      const cv::Vec2f a = part.at<cv::Vec2f>(y, x), b = doubled.at<cv::Vec2f>(y + roi.y, x + roi.x);
      if (std::isnan(b[0])) EXPECT_TRUE(std::isnan(a[0]));
      else EXPECT_EQ(a, b);
    }
  std::vector<std::vector<cv::Point2d>> xy(10);
  std::vector<std::vector<double>> ang(10);
  std::vector<AlignJob> jobs;
  for (int k = 0; k < 10; ++k) {
    for (int i = 0; i < 40; ++i) {
      xy[k].emplace_back((13 * i + 5 * k) % 50, (17 * i + 3 * k) % 50);
      ang[k].push_back(angles.at<double>(40 + (17 * i) % 50, 60 + (13 * i) % 50));
    }
    jobs.push_back(AlignJob{&xy[k], &ang[k], {25.0, 25.0}, {60.0 + k - 5, 40.0 - k + 3}});
  }
  for (int radius : {0, 3}) {
    const auto by_angle = align_corners_and_rolls(angles, jobs, radius, 6, 2);
    const auto by_doubled = align_corners_and_rolls(doubled, jobs, radius, 6, 2);
    for (size_t k = 0; k < jobs.size(); ++k) {
      EXPECT_EQ(by_doubled[k].corner, by_angle[k].corner) << k;
      EXPECT_NEAR(by_doubled[k].roll, by_angle[k].roll, 1e-6) << k;
      EXPECT_NEAR(by_doubled[k].quality, by_angle[k].quality, 1e-6) << k;
    }
  }
  EXPECT_THROW(align_corners_and_rolls(cv::Mat(5, 5, CV_64FC2), jobs, 3, 6, 2), std::invalid_argument);
}
