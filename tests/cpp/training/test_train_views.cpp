// train_views: the same template sets as render + add_template one view at a time, for any
// number of threads, in view order, with skipped views reported and bad input rejected.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "io/mesh.hpp"
#include "render/views.hpp"
#include "training/train_views.hpp"

using namespace posemotion;

namespace {
const render::Intrinsics kK{572.4114, 573.57043, 325.2611, 242.04899, 0.0};

const render::Renderer& ape() {
  static const render::Renderer r(
      io::load_mesh(std::string(POSEMOTION_SOURCE_DIR) + "/tests/data/lmo_sample/models/obj_000001.ply", 0.001));
  return r;
}

std::vector<Eigen::Matrix4d> views(int n, double radius) {
  render::ViewSpec spec;
  spec.n = n;
  spec.radii = {radius};
  spec.min_elevation = 0.2;
  spec.max_elevation = 1.4;
  return render::sample_views(spec).T_cam_obj;
}

linemod::Settings two_modalities() {
  linemod::Settings s;
  s.modalities = {linemod::Modality::ColorGradient, linemod::Modality::DepthNormal};
  return s;
}

// The reference path: one render, padded crop, Detector::add_template.
linemod::Detector one_by_one(const std::vector<Eigen::Matrix4d>& poses, int pad) {
  linemod::Detector det(two_modalities());
  render::RenderOptions ro;
  ro.normals = false;
  for (const auto& T : poses) {
    const render::RenderResult r = ape().render(T, kK, ro);
    const int px0 = std::max(0, r.x0 - pad), py0 = std::max(0, r.y0 - pad);
    const int px1 = std::min(640, r.x0 + r.width + pad), py1 = std::min(480, r.y0 + r.height + pad);
    cv::Mat color(py1 - py0, px1 - px0, CV_8UC3, cv::Scalar::all(0)), mask(color.size(), CV_8U, cv::Scalar(0)),
        depth(color.size(), CV_16U, cv::Scalar(0));
    for (int y = 0; y < r.height; ++y) {
      for (int x = 0; x < r.width; ++x) {
        const size_t o = static_cast<size_t>(y * r.width + x);
        const int cy = y + r.y0 - py0, cx = x + r.x0 - px0;
        color.at<cv::Vec3b>(cy, cx) = cv::Vec3b(r.color[3 * o], r.color[3 * o + 1], r.color[3 * o + 2]);
        mask.at<uint8_t>(cy, cx) = r.mask[o];
        depth.at<uint16_t>(cy, cx) = r.depth_mm[o];
      }
    }
    Eigen::Matrix3d Kc;
    Kc << kK.fx, 0, kK.cx - px0, 0, kK.fy, kK.cy - py0, 0, 0, 1;
    det.add_template("ape", linemod::Frame{color, depth, Kc}, mask, T);
  }
  return det;
}
}  // namespace

TEST(TrainViews, SameSetsAsAddTemplateForAnyThreadCount) {
  const auto poses = views(6, 0.6);
  const std::vector<uint8_t> reference = one_by_one(poses, 6).serialize();
  for (int threads : {1, 2, 3}) {
    linemod::Detector det(two_modalities());
    training::TrainOptions o;
    o.threads = threads;
    const auto out = training::train_views(det, ape(), "ape", kK, poses, o);
    ASSERT_EQ(out.size(), poses.size());
    for (size_t i = 0; i < out.size(); ++i) {
      EXPECT_EQ(out[i].template_id, static_cast<int>(i)) << out[i].skipped;
      EXPECT_TRUE(det.template_set(static_cast<int>(i)).has_pose);
      EXPECT_TRUE(det.template_set(static_cast<int>(i)).T_cam_obj.isApprox(poses[i], 1e-12));
    }
    EXPECT_EQ(det.serialize(), reference) << threads << " threads";
  }
}

TEST(TrainViews, SkippedViewsKeepTheOrderOfTheOthers) {
  auto poses = views(3, 0.6);
  poses[1](0, 3) += 5.0;                    // outside the image
  poses.push_back(views(1, 40.0).front());  // a few pixels: too few features
  linemod::Detector det;
  training::TrainOptions o;
  o.threads = 2;
  const auto out = training::train_views(det, ape(), "ape", kK, poses, o);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].template_id, 0);
  EXPECT_EQ(out[1].template_id, -1);
  EXPECT_EQ(out[1].skipped, "object not visible");
  EXPECT_EQ(out[2].template_id, 1);
  EXPECT_EQ(out[3].template_id, -1);
  EXPECT_FALSE(out[3].skipped.empty());  // linemod's reason (image or mask too small)
  EXPECT_EQ(det.num_templates(), 2);
  EXPECT_TRUE(det.template_set(1).T_cam_obj.isApprox(poses[2], 1e-12));
}

TEST(TrainViews, BadInputThrowsBeforeAnyWork) {
  linemod::Detector det;
  auto poses = views(2, 0.6);
  auto message = [&](const std::string& cls, const std::vector<Eigen::Matrix4d>& p) -> std::string {
    try {
      training::train_views(det, ape(), cls, kK, p, training::TrainOptions{});
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "<no error>";
  };
  EXPECT_EQ(message("", poses).rfind("class_id", 0), 0u);
  poses[1](0, 0) = 2.0;
  EXPECT_EQ(message("ape", poses).rfind("views[1]", 0), 0u);
  EXPECT_EQ(det.num_templates(), 0);
}
