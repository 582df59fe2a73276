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
  cv::Mat img(160, 200, CV_8UC3);
  cv::randu(img, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(7, 7), 2.0);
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
