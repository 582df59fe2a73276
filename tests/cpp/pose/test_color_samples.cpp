// The colour check from per-template samples: the samples lie on the seen surface, move
// rigidly with the hypothesis, agree with the render-based check, and the bank takes each
// template set's samples once.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "pose/color_check.hpp"
#include "pose/color_samples.hpp"

#include "cube_mesh.hpp"

using namespace posemotion;
using pose::ColorCheckOptions;

namespace {

const render::Intrinsics kK{500.0, 500.0, 160.0, 120.0, 0.0};

// Rolled by `roll` radians about the optical axis, at (x, 0, z).
Eigen::Matrix4d at(double x, double z, double roll = 0.0) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T(0, 3) = x;
  T(2, 3) = z;
  return T;
}

// Two 0.1 m cubes side by side along the object's x: red at x < 0, green at x > 0.
io::Mesh red_green_bar() {
  const io::Mesh red = test::colored_cube(220, 30, 20), green = test::colored_cube(30, 200, 40);
  io::Mesh m;
  m.vertices.resize(16, 3);
  m.colors.resize(16, 3);
  m.faces.resize(24, 3);
  for (int i = 0; i < 8; ++i) {
    m.vertices.row(i) = red.vertices.row(i) + Eigen::RowVector3d(-0.05, 0.0, 0.0);
    m.vertices.row(8 + i) = green.vertices.row(i) + Eigen::RowVector3d(0.05, 0.0, 0.0);
    m.colors.row(i) = red.colors.row(i);
    m.colors.row(8 + i) = green.colors.row(i);
  }
  m.faces.topRows(12) = red.faces;
  m.faces.bottomRows(12) = red.faces.array() + 8;
  return m;
}

cv::Mat red_left_green_right() {
  cv::Mat scene(240, 320, CV_8UC3, cv::Scalar(30, 200, 40));       // green (RGB order)
  scene(cv::Rect(0, 0, 160, 240)).setTo(cv::Scalar(230, 20, 30));  // red left half
  return scene;
}

}  // namespace

TEST(ColorSamples, LieOnTheSeenSurfaceWithTheirColours) {
  const render::Renderer cube(test::colored_cube(220, 30, 20));
  const pose::ColorSamples s = pose::sample_surface_colors(cube, at(0.0, 1.0), kK, 320, 240, 50);
  ASSERT_EQ(s.points_obj.size(), 50u);
  ASSERT_EQ(s.hue.size(), 50u);
  for (size_t i = 0; i < s.points_obj.size(); ++i) {
    const Eigen::Vector3d& p = s.points_obj[i];
    EXPECT_NEAR(p.z(), -0.05, 1e-6);  // the face towards the camera
    EXPECT_LE(p.head<2>().cwiseAbs().maxCoeff(), 0.05 + 1e-6);
    EXPECT_NEAR(s.hue[i], 3.0, 1.0);  // the red of the vertices (shading keeps the hue)
    EXPECT_GT(s.saturation[i], 0.8);
  }
  EXPECT_TRUE(pose::sample_surface_colors(cube, at(5.0, 1.0), kK, 320, 240, 50).points_obj.empty());
}

TEST(ColorSamples, MoveWithTheHypothesisAndAgreeWithTheRenderedCheck) {
  const render::Renderer bar(red_green_bar());
  const cv::Mat scene = red_left_green_right();
  const ColorCheckOptions o;
  const pose::ColorSamples s = pose::sample_surface_colors(bar, at(0.0, 1.0), kK, 320, 240, o.samples);
  struct Case {
    Eigen::Matrix4d T;
    double expected;
  };
  const double pi = std::acos(-1.0);
  const std::vector<Case> cases = {
      {at(0.0, 1.0), 1.0},          // red over red, green over green
      {at(0.0, 1.0, pi), 0.0},      // rolled half a turn: each colour over the other
      {at(0.0, 1.2, pi / 2), 0.5},  // upright, farther: half of each cube over each half
      {at(-0.2, 1.0), 0.5},         // both over the red half: the red cube agrees
      {at(0.12, 0.8, 0.3), 0.5},    // both over the green half, nearer and rolled
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.T(0, 3));
    const double sampled = pose::sampled_color_agreement(s, c.T, kK, scene, o);
    const double rendered = pose::color_agreements(bar, {c.T}, kK, scene, o, 1)[0];
    EXPECT_NEAR(sampled, c.expected, 0.06);
    EXPECT_NEAR(sampled, rendered, 0.06);
  }
  EXPECT_EQ(pose::sampled_color_agreement(s, at(5.0, 1.0), kK, scene, o), 0.0);   // outside the image
  EXPECT_EQ(pose::sampled_color_agreement(s, at(0.0, -1.0), kK, scene, o), 0.0);  // behind the camera
}

TEST(ColorSampleBank, TakesEachTemplateSetsSamplesOnceAndIgnoresTheThreadCount) {
  const render::Renderer bar(red_green_bar());
  const cv::Mat scene = red_left_green_right();
  pose::ColorSampleBank bank(bar, ColorCheckOptions{});
  const double pi = std::acos(-1.0);
  // set 7 learnt upright, set 9 learnt rolled by half a turn; hypotheses of both, twice
  const std::vector<int64_t> ids = {7, 9, 7, 9};
  const std::vector<Eigen::Matrix4d> train = {at(0.0, 1.0), at(0.0, 1.0, pi), at(0.0, 1.0), at(0.0, 1.0, pi)};
  const std::vector<render::Intrinsics> Ks(4, kK);
  const std::vector<Eigen::Matrix4d> poses = {at(0.0, 1.0), at(0.0, 1.0), at(0.0, 1.0, pi), at(-0.2, 1.0)};
  const std::vector<double> one = bank.agreements(ids, train, Ks, poses, kK, scene, 1);
  EXPECT_EQ(bank.size(), 2u);
  ASSERT_EQ(one.size(), 4u);
  // (a sample on the border between the two cubes may read the other half)
  EXPECT_NEAR(one[0], 1.0, 0.04);
  EXPECT_NEAR(one[1], 1.0, 0.04);  // the same surface, whichever set saw it
  EXPECT_NEAR(one[2], 0.0, 0.04);
  EXPECT_NEAR(one[3], 0.5, 0.06);
  // held samples are used again: a different training pose under a held id changes nothing
  const std::vector<Eigen::Matrix4d> other(4, at(0.3, 2.0));
  EXPECT_EQ(bank.agreements(ids, other, Ks, poses, kK, scene, 2), one);
  pose::ColorSampleBank fresh(bar, ColorCheckOptions{});
  EXPECT_EQ(fresh.agreements(ids, train, Ks, poses, kK, scene, 2), one);
  EXPECT_EQ(bank.size(), 2u);
  EXPECT_TRUE(bank.agreements({}, {}, {}, {}, kK, scene, 0).empty());
}

TEST(ColorSampleBank, BadInputsAreNamed) {
  const render::Renderer bar(red_green_bar());
  const cv::Mat scene = red_left_green_right();
  ColorCheckOptions bad;
  bad.samples = 0;
  EXPECT_THROW(pose::ColorSampleBank(bar, bad), std::invalid_argument);
  pose::ColorSampleBank bank(bar, ColorCheckOptions{});
  auto message = [&](const std::vector<int64_t>& ids, const std::vector<render::Intrinsics>& Ks, const cv::Mat& img) {
    try {
      bank.agreements(ids, {at(0.0, 1.0)}, Ks, {at(0.0, 1.0)}, kK, img, 1);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(message({1, 2}, {kK}, scene).rfind("template_ids, T_train, K_train, T_cam_obj:", 0), 0u);
  EXPECT_EQ(message({1}, {kK}, cv::Mat(240, 320, CV_8UC1)).rfind("color:", 0), 0u);
  EXPECT_EQ(message({1}, {render::Intrinsics{0.0, 500.0, 160.0, 120.0, 0.0}}, scene).rfind("K", 0), 0u);
  EXPECT_EQ(bank.size(), 0u);
}

TEST(ColorSampleBank, NonFinitePosesAreNamed) {
  const render::Renderer bar(red_green_bar());
  const cv::Mat scene = red_left_green_right();
  pose::ColorSampleBank bank(bar, ColorCheckOptions{});
  Eigen::Matrix4d bad = at(0.0, 1.0);
  bad(0, 0) = std::nan("");
  auto message = [&](const Eigen::Matrix4d& train, const Eigen::Matrix4d& pose) {
    try {
      bank.agreements({1}, {train}, {kK}, {pose}, kK, scene, 1);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(message(bad, at(0.0, 1.0)), "T_train: pose 0 has NaN or infinite entries");
  EXPECT_EQ(message(at(0.0, 1.0), bad), "T_cam_obj: pose 0 has NaN or infinite entries");
  EXPECT_EQ(bank.size(), 0u);
}
