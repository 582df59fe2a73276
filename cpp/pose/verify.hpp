#pragma once
// Occlusion-aware agreements of pose hypotheses with an RGB-D frame (the estimator's
// verification; python/posemotion/pose/verify.py documents the measures). One colour render
// per pose; many poses of one model are checked in one call on several threads.
//
// A rendered pixel whose measured depth lies more than `tolerance` in front of the model is
// occluded by something else (the visibility test of BOP's VSD, Hodan et al. 2018): it is
// neither support nor contradiction. Per pose:
//  - depth: share of the unoccluded silhouette pixels whose depth agrees within tolerance / 2;
//  - edges: mean |cos| of the render's gradient orientation against the scene's (from the
//    doubled-angle image) at the unoccluded edge pixels of the render;
//  - color: the hue agreement (color_check.hpp) over the unoccluded silhouette (NaN without
//    colours);
//  - visible: the unoccluded share of the silhouette;
//  - silhouette: at the ring just outside the silhouette the scene lies beyond the model by
//    more than the tolerance (support), or continues its surface (contradiction).
// Each share is taken over at least `min_visible_share` of its pixels.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "pose/color_check.hpp"
#include "render/renderer.hpp"

namespace posemotion::pose {

struct VerifyOptions {
  double tolerance = 0.01;              // metres
  double min_visible_share = 0.25;      // the smallest denominator, as a share of the pixels
  double render_edge_magnitude = 30.0;  // render gradients weaker than this are no edge
  int crop_pad = 3;                     // background pixels around the render's crop
  int ring_inner = 2, ring_outer = 5;   // silhouette ring, chessboard pixels outside the silhouette
  bool color = true;                    // false: the mesh has no colours, `color` is NaN
  double grey_saturation = 0.25;        // the colour check's (color_check.hpp)
  double hue_tolerance_deg = 30.0;
};

struct Agreement {
  double depth = 0.0, edges = 0.0, color = 0.0, visible = 0.0, silhouette = 0.0;
};

// Throws std::invalid_argument naming the field for a non-positive or non-finite tolerance,
// a share outside [0, 1], a negative magnitude or pad, or a ring with 0 < inner < outer unmet.
void validate_verify(const VerifyOptions& options);

// The agreements of the render at each pose. `scene_rgb` HxW CV_8UC3 RGB, `scene_depth` HxW
// CV_16UC1 millimetres (0 = none), `doubled` HxW CV_32FC2 (gradient_doubled_image; NaN where
// weak). The renders are the checks': colour, no normals, back faces culled when the mesh
// allows. A pose whose render is empty gets all zeros. `threads` <= 0: all cores; the result
// does not depend on `threads`.
std::vector<Agreement> verify_agreements(const render::Renderer& renderer,
                                         const std::vector<Eigen::Matrix4d>& T_cam_obj, const render::Intrinsics& K,
                                         const cv::Mat& scene_rgb, const cv::Mat& scene_depth, const cv::Mat& doubled,
                                         const VerifyOptions& options, int threads);

// The agreements of one render (as above); exposed for tests.
Agreement verify_render(const render::RenderResult& r, const cv::Mat& scene_rgb, const cv::Mat& scene_depth,
                        const cv::Mat& doubled, const VerifyOptions& options);

}  // namespace posemotion::pose
