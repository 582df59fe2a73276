// The occlusion-aware verification: each agreement on a cube in front of a wall, occluders,
// a pose inside a surface, thread independence and bad options.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "pose/gradient_angles.hpp"
#include "pose/verify.hpp"

#include "cube_mesh.hpp"

using namespace posemotion;
using pose::VerifyOptions;

namespace {
// The red cube; the headlight shades its faces differently when it is turned.
io::Mesh cube() { return test::colored_cube(220, 30, 20); }

Eigen::Matrix4d at(double x, double z, double turn = 0.0) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                        Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T(0, 3) = x;
  T(2, 3) = z;
  return T;
}

const render::Intrinsics kK{500.0, 500.0, 160.0, 120.0, 0.0};

// The scene: the cube's render pasted on a grey wall `wall_m` metres away.
struct Scene {
  cv::Mat rgb, depth, doubled;
};

Scene scene_of(const render::Renderer& renderer, const Eigen::Matrix4d& T, double wall_m) {
  render::RenderOptions ro;
  ro.width = 320;
  ro.height = 240;
  ro.color = true;
  ro.normals = false;
  const render::RenderResult r = renderer.render(T, kK, ro);
  Scene s{cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(90)),
          cv::Mat(240, 320, CV_16UC1, cv::Scalar(static_cast<double>(1000.0 * wall_m)))};
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const size_t i = static_cast<size_t>(y * r.width + x);
      if (!r.mask[i]) continue;
      s.rgb.at<cv::Vec3b>(y + r.y0, x + r.x0) = cv::Vec3b(r.color[3 * i], r.color[3 * i + 1], r.color[3 * i + 2]);
      s.depth.at<uint16_t>(y + r.y0, x + r.x0) = static_cast<uint16_t>(std::lround(1000.0 * r.depth[i]));
    }
  s.doubled = pose::gradient_doubled_image(s.rgb, 10.0);
  return s;
}

VerifyOptions options() {
  VerifyOptions o;
  o.tolerance = 0.01;
  return o;
}
}  // namespace

TEST(Verify, TheTruePoseAgreesOnEveryMeasure) {
  const render::Renderer renderer(cube());
  const Eigen::Matrix4d T = at(0.0, 1.0, 0.4);
  const Scene s = scene_of(renderer, T, 1.5);
  const auto a = pose::verify_agreements(renderer, {T}, kK, s.rgb, s.depth, s.doubled, options(), 1)[0];
  EXPECT_GT(a.depth, 0.99);
  EXPECT_GT(a.edges, 0.9);
  EXPECT_EQ(a.color, 1.0);
  EXPECT_EQ(a.visible, 1.0);
  EXPECT_EQ(a.silhouette, 1.0);  // the wall lies far beyond the whole ring
}

TEST(Verify, AWrongPoseDisagreesAndAnOccluderIsLeftOut) {
  const render::Renderer renderer(cube());
  const Eigen::Matrix4d T = at(0.0, 1.0, 0.4);
  Scene s = scene_of(renderer, T, 1.5);
  const auto shifted =
      pose::verify_agreements(renderer, {at(0.03, 1.04, 0.9)}, kK, s.rgb, s.depth, s.doubled, options(), 1)[0];
  EXPECT_LT(shifted.depth, 0.6);
  EXPECT_LT(shifted.edges, 0.8);
  // a board 0.3 m in front of the left half: hidden, neither support nor contradiction
  s.depth(cv::Rect(0, 0, 160, 240)).setTo(cv::Scalar(700));
  s.rgb(cv::Rect(0, 0, 160, 240)).setTo(cv::Scalar(40, 160, 40));
  s.doubled = pose::gradient_doubled_image(s.rgb, 10.0);
  const auto hidden = pose::verify_agreements(renderer, {T}, kK, s.rgb, s.depth, s.doubled, options(), 1)[0];
  EXPECT_GT(hidden.visible, 0.3);
  EXPECT_LT(hidden.visible, 0.7);
  EXPECT_GT(hidden.depth, 0.99);
  EXPECT_EQ(hidden.color, 1.0);
  EXPECT_GT(hidden.edges, 0.85);
  EXPECT_EQ(hidden.silhouette, 1.0);
}

TEST(Verify, APoseInsideASurfaceHasNoSilhouetteSupport) {
  const render::Renderer renderer(cube());
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();  // face on: the front face is flat at 0.95 m
  T(2, 3) = 1.0;
  Scene s = scene_of(renderer, T, 1.5);
  const auto standing = pose::verify_agreements(renderer, {T}, kK, s.rgb, s.depth, s.doubled, options(), 1)[0];
  EXPECT_EQ(standing.silhouette, 1.0);
  s.depth.setTo(cv::Scalar(950));  // a wall that continues the face all around: the cube is painted on it
  const auto a = pose::verify_agreements(renderer, {T}, kK, s.rgb, s.depth, s.doubled, options(), 1)[0];
  EXPECT_GT(a.depth, 0.99);
  EXPECT_EQ(a.silhouette, 0.0);
}

TEST(Verify, ResultsDoNotDependOnThreadsAndAnEmptyRenderIsZero) {
  const render::Renderer renderer(cube());
  const Scene s = scene_of(renderer, at(0.0, 1.0, 0.4), 1.5);
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 9; ++i) poses.push_back(at(0.01 * (i - 4), 1.0 + 0.01 * i, 0.1 * i));
  poses.push_back(at(5.0, 1.0));  // outside the image
  const auto one = pose::verify_agreements(renderer, poses, kK, s.rgb, s.depth, s.doubled, options(), 1);
  const auto two = pose::verify_agreements(renderer, poses, kK, s.rgb, s.depth, s.doubled, options(), 2);
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(one[i].depth, two[i].depth);
    EXPECT_EQ(one[i].edges, two[i].edges);
    EXPECT_EQ(one[i].silhouette, two[i].silhouette);
  }
  EXPECT_EQ(one.back().depth, 0.0);
  EXPECT_EQ(one.back().visible, 0.0);
  VerifyOptions grey = options();
  grey.color = false;
  EXPECT_TRUE(
      std::isnan(pose::verify_agreements(renderer, {poses[0]}, kK, s.rgb, s.depth, s.doubled, grey, 1)[0].color));
}

TEST(Verify, BadOptionsAndImagesAreNamed) {
  const render::Renderer renderer(cube());
  const Scene s = scene_of(renderer, at(0.0, 1.0), 1.5);
  auto message = [&](VerifyOptions o, const cv::Mat& depth, const cv::Mat& doubled) -> std::string {
    try {
      pose::verify_agreements(renderer, {at(0.0, 1.0)}, kK, s.rgb, depth, doubled, o, 1);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  VerifyOptions o = options();
  o.tolerance = -1.0;
  EXPECT_NE(message(o, s.depth, s.doubled).find("tolerance"), std::string::npos);
  o = options();
  o.ring_inner = 0;
  EXPECT_NE(message(o, s.depth, s.doubled).find("ring"), std::string::npos);
  o = options();
  o.crop_pad = 0;
  EXPECT_NE(message(o, s.depth, s.doubled).find("crop_pad"), std::string::npos);
  cv::Mat float_depth;
  s.depth.convertTo(float_depth, CV_32F);
  EXPECT_NE(message(options(), float_depth, s.doubled).find("depth"), std::string::npos);
  EXPECT_NE(message(options(), s.depth, s.doubled(cv::Rect(0, 0, 10, 10))).find("doubled"), std::string::npos);
}
