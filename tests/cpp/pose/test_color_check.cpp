// The colour check: the agreement rule, the batched renders, and bad options.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "pose/color_check.hpp"

#include "cube_mesh.hpp"

using namespace posemotion;
using pose::ColorCheckOptions;

namespace {

Eigen::Matrix4d at(double x, double z) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 3) = x;
  T(2, 3) = z;
  return T;
}

const render::Intrinsics kK{500.0, 500.0, 160.0, 120.0, 0.0};
}  // namespace

TEST(ColorCheck, PairsAgreeWhenBothAreGreyOrBothSaturatedWithCloseHues) {
  const ColorCheckOptions o;
  auto agree = [&](cv::Vec3b a, cv::Vec3b b) { return pose::color_agreement({a}, {b}, o); };
  EXPECT_EQ(agree({200, 200, 200}, {40, 40, 40}), 1.0);  // white and dark grey: both unsaturated
  EXPECT_EQ(agree({255, 0, 0}, {200, 60, 0}), 1.0);      // red and a reddish orange: 18 deg apart
  EXPECT_EQ(agree({255, 0, 0}, {0, 255, 0}), 0.0);       // red and green
  EXPECT_EQ(agree({255, 0, 0}, {200, 200, 200}), 0.0);   // saturated and grey
  EXPECT_EQ(agree({255, 0, 10}, {255, 10, 0}), 1.0);     // hue wraps around 0 / 360
  EXPECT_DOUBLE_EQ(pose::color_agreement({{255, 0, 0}, {0, 0, 255}}, {{250, 0, 0}, {250, 0, 0}}, o), 0.5);
  EXPECT_EQ(pose::color_agreement({}, {}, o), 0.0);
  EXPECT_THROW(pose::color_agreement({{1, 2, 3}}, {}, o), std::invalid_argument);
}

TEST(ColorCheck, EachPoseIsJudgedByTheSceneUnderItsOwnSilhouette) {
  const render::Renderer red(test::colored_cube(220, 30, 20));
  cv::Mat scene(240, 320, CV_8UC3, cv::Scalar(30, 200, 40));       // green (RGB order)
  scene(cv::Rect(0, 0, 160, 240)).setTo(cv::Scalar(230, 20, 30));  // red left half
  const std::vector<Eigen::Matrix4d> poses = {at(-0.1, 1.0), at(0.1, 1.0), at(0.0, 1.0), at(5.0, 1.0)};
  const auto one = pose::color_agreements(red, poses, kK, scene, ColorCheckOptions{}, 1);
  ASSERT_EQ(one.size(), 4u);
  EXPECT_EQ(one[0], 1.0);          // over the red half
  EXPECT_EQ(one[1], 0.0);          // over the green half
  EXPECT_NEAR(one[2], 0.5, 0.05);  // straddling both
  EXPECT_EQ(one[3], 0.0);          // outside the image: nothing to compare
  const auto two = pose::color_agreements(red, poses, kK, scene, ColorCheckOptions{}, 2);
  EXPECT_EQ(one, two);  // the threads change nothing
  ColorCheckOptions half;
  half.resolution = 0.5;  // a quarter of the pixels: the same verdicts away from the border
  const auto coarse = pose::color_agreements(red, poses, kK, scene, half, 2);
  EXPECT_EQ(coarse[0], 1.0);
  EXPECT_EQ(coarse[1], 0.0);
  EXPECT_NEAR(coarse[2], 0.5, 0.08);
  EXPECT_EQ(coarse[3], 0.0);
  ColorCheckOptions few;
  few.samples = 1;  // the first silhouette pixel only (top-left of the straddling cube: red)
  EXPECT_EQ(pose::color_agreements(red, {at(0.0, 1.0)}, kK, scene, few, 1)[0], 1.0);
}

TEST(ColorCheck, BadOptionsAndImagesAreNamed) {
  const render::Renderer red(test::colored_cube(220, 30, 20));
  const cv::Mat scene(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  auto message = [&](ColorCheckOptions o, const cv::Mat& img) {
    try {
      pose::color_agreements(red, {at(0.0, 1.0)}, kK, img, o, 1);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  ColorCheckOptions o;
  o.samples = 0;
  EXPECT_EQ(message(o, scene).rfind("samples:", 0), 0u);
  o = ColorCheckOptions{};
  o.grey_saturation = std::nan("");
  EXPECT_EQ(message(o, scene).rfind("grey_saturation:", 0), 0u);
  o = ColorCheckOptions{};
  o.hue_tolerance_deg = 200.0;
  EXPECT_EQ(message(o, scene).rfind("hue_tolerance_deg:", 0), 0u);
  o = ColorCheckOptions{};
  o.resolution = 0.0;
  EXPECT_EQ(message(o, scene).rfind("resolution:", 0), 0u);
  EXPECT_EQ(message(ColorCheckOptions{}, cv::Mat(240, 320, CV_8UC1)).rfind("color:", 0), 0u);
}
