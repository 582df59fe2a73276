// The vectorised matching-time quantization must label every pixel exactly as the per-pixel
// training path does (the training path also returns strength and angle), on the real frames,
// at both pyramid levels.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "linemod/quantize.hpp"
#include "lm_test_util.hpp"

namespace lm = posemotion::linemod;

namespace {

int differing_pixels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return cv::countNonZero(diff);
}

TEST(FastPaths, NormalLabelsEqualThePerPixelPath) {
  const Eigen::Matrix3d K = lmtest::linemod_K();
  lm::Settings s;
  for (const std::string depth_file : {std::string(lmtest::kLinemodDir) + "0000_dep.png",
                                       std::string(lmtest::kLinemodDir) + "train_dep.png",
                                       std::string(lmtest::kBearing) + "depth0.png"}) {
    cv::Mat depth = lmtest::read_gray(depth_file);
    ASSERT_EQ(depth.type(), CV_16U);
    double scale = 1.0;
    for (int level = 0; level < 2; ++level) {
      if (level > 0) {
        cv::Mat half;
        cv::resize(depth, half, cv::Size(depth.cols / 2, depth.rows / 2), 0, 0, cv::INTER_NEAREST);
        depth = half;
        scale *= 0.5;
      }
      const lm::Quantized fast =
          lm::quantize_normals(depth, K(0, 0) * scale, K(1, 1) * scale, K(0, 2) * scale, K(1, 2) * scale, s, false);
      const lm::Quantized ref =
          lm::quantize_normals(depth, K(0, 0) * scale, K(1, 1) * scale, K(0, 2) * scale, K(1, 2) * scale, s, true);
      EXPECT_GT(cv::countNonZero(ref.bits), depth.total() / 200) << depth_file;  // the frames have surfaces
      EXPECT_EQ(differing_pixels(fast.bits, ref.bits), 0) << depth_file << " level " << level;
    }
  }
}

}  // namespace
