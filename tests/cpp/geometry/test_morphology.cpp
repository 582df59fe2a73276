#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <random>
#include <stdexcept>

#include "geometry/morphology.hpp"

using posemotion::geometry::dilate_mask;
using posemotion::geometry::max_filter;

namespace {

// The maximum over the square clipped to the image, written out pixel by pixel.
double window_max(const cv::Mat& a, int y, int x, int r) {
  double best = -1e300;
  for (int v = std::max(0, y - r); v <= std::min(a.rows - 1, y + r); ++v)
    for (int u = std::max(0, x - r); u <= std::min(a.cols - 1, x + r); ++u) best = std::max(best, a.at<double>(v, u));
  return best;
}

}  // namespace

TEST(DilateMask, GrowsASquareAndTreatsAnyNonZeroAsSet) {
  cv::Mat mask = cv::Mat::zeros(7, 9, CV_8U);
  mask.at<uint8_t>(3, 4) = 7;
  cv::Mat out;
  dilate_mask(mask, 1, out);
  ASSERT_EQ(out.type(), CV_8U);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x) {
      const bool inside = std::abs(y - 3) <= 1 && std::abs(x - 4) <= 1;
      EXPECT_EQ(out.at<uint8_t>(y, x), inside ? 1 : 0) << y << "," << x;
    }
}

TEST(DilateMask, OutsideCountsAsUnsetAndRadiusZeroCopies) {
  cv::Mat mask = cv::Mat::zeros(5, 5, CV_8U);
  mask.at<uint8_t>(0, 0) = 255;
  cv::Mat out;
  dilate_mask(mask, 2, out);
  EXPECT_EQ(cv::countNonZero(out), 9);  // the corner's square clipped to the image
  EXPECT_EQ(out.at<uint8_t>(4, 4), 0);
  dilate_mask(mask, 0, out);
  EXPECT_EQ(cv::countNonZero(out), 1);
  EXPECT_EQ(out.at<uint8_t>(0, 0), 1);
  dilate_mask(mask, 1 << 30, out);  // a huge radius fills the image, no huge kernel
  EXPECT_EQ(cv::countNonZero(out), 25);
}

TEST(DilateMask, WritesIntoAGivenBufferOfTheRightSize) {
  cv::Mat mask = cv::Mat::zeros(4, 6, CV_8U);
  mask.at<uint8_t>(2, 2) = 1;
  std::vector<uint8_t> storage(24, 9);
  cv::Mat out(4, 6, CV_8U, storage.data());
  dilate_mask(mask, 1, out);
  EXPECT_EQ(out.data, storage.data());
  EXPECT_EQ(std::count(storage.begin(), storage.end(), 1), 9);
  EXPECT_EQ(std::count(storage.begin(), storage.end(), 0), 15);
}

TEST(MaxFilter, EqualsTheClippedWindowMaximum) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  cv::Mat a(13, 17, CV_64F);
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) a.at<double>(y, x) = u(rng);
  for (int r : {0, 1, 3, 40}) {
    cv::Mat out;
    max_filter(a, r, out);
    ASSERT_EQ(out.type(), CV_64F);
    for (int y = 0; y < a.rows; ++y)
      for (int x = 0; x < a.cols; ++x) EXPECT_EQ(out.at<double>(y, x), window_max(a, y, x, r)) << r;
  }
}

TEST(Morphology, RejectsWrongTypesAndNegativeRadii) {
  cv::Mat out;
  EXPECT_THROW(dilate_mask(cv::Mat::zeros(3, 3, CV_16U), 1, out), std::invalid_argument);
  EXPECT_THROW(dilate_mask(cv::Mat::zeros(3, 3, CV_8U), -1, out), std::invalid_argument);
  EXPECT_THROW(max_filter(cv::Mat::zeros(3, 3, CV_32F), 1, out), std::invalid_argument);
  EXPECT_THROW(max_filter(cv::Mat::zeros(3, 3, CV_64F), -2, out), std::invalid_argument);
}
