#pragma once
// Depth refinement of pose hypotheses against a depth frame (python/posemotion/pose/refine.py
// documents the method; this is its hot path, many hypotheses of one model per call):
//
//  1. Shift along the viewing ray: `ray_shift_iterations` times, the check render's median
//     depth residual over the pixels with depth, taken again over the residuals within the
//     tolerance of that median (so an occluder does not drag it), scales the translation
//     (eq. 3.26 over the whole visible surface; the image position is kept), unless it
//     exceeds `max_ray_shift`.
//  2. Projective point-to-plane ICP (icp::icp_projective_passes, shrinking gates) of the
//     model surface seen at the shifted pose that the scene does not hide: the model
//     render's pixels, minus those whose scene depth lies more than the tolerance in front,
//     back-projected and spread evenly down to `model_points`.
//  3. ICP is kept only when the occlusion-aware depth agreement (verify.hpp's depth share)
//     does not drop and the turn is at most `max_turn_rad`: on smooth or noisy depth ICP
//     slides, and the template's orientation is then the better one.
#include <Eigen/Core>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "icp/point_types.hpp"
#include "render/renderer.hpp"

namespace posemotion::pose {

struct DepthRefineOptions {
  double tolerance = 0.01;                            // depth-check tolerance, metres
  double gate = 0.01;                                 // ICP correspondence gate of the first pass, metres
  std::vector<double> gate_schedule{1.0, 0.5, 0.25};  // fractions of `gate`, one ICP pass each
  int model_points = 1000;                            // ICP source points at most
  int window = 2;                                     // projective association window (pixels)
  int max_iterations = 15;                            // per ICP pass
  double max_turn_rad = 0.17453292519943295;          // largest ICP turn kept (10 degrees)
  int ray_shift_iterations = 2;
  // A larger shift is not made: the median then lies on something else, such as an occluder
  // hiding most of the object (metres; the estimator passes half the object's diameter).
  double max_ray_shift = std::numeric_limits<double>::infinity();
  double min_visible_share = 0.25;  // the depth share's smallest denominator (verify.hpp)
  // false: step 3 checks the turn only, and depth_fraction is left NaN (two renders fewer,
  // for a refinement whose result is verified anyway)
  bool compare_agreement = true;
};

struct DepthRefinement {
  Eigen::Matrix4d T_cam_obj = Eigen::Matrix4d::Identity();  // the refined pose
  double depth_fraction = 0.0;                              // occlusion-aware depth agreement at T_cam_obj
  bool icp_ran = false;                                     // ICP had enough model points and returned a pose
  bool icp_accepted = false;                                // ... and that pose was kept (step 3)
  double icp_rmse = 0.0, icp_fitness = 0.0;                 // of the ICP result when it ran, metres / share
};

// Throws std::invalid_argument naming the field: a tolerance, gate or turn that is not
// positive and finite, an empty schedule or a fraction that is not positive and finite,
// fewer than 10 model points, a window outside [0, 10], max_iterations < 1,
// ray_shift_iterations < 0, a max_ray_shift that is not positive (infinity allowed) or a
// share outside [0, 1].
void validate_depth_refine(const DepthRefineOptions& options);

// The occlusion-aware depth agreement of a render with `scene_depth` (CV_16UC1 mm): the
// share of its pixels whose depth agrees within tolerance / 2 among those not hidden by
// something more than the tolerance in front, over at least min_visible_share of them;
// 0 for an empty render.
double depth_share(const render::RenderResult& r, const cv::Mat& scene_depth, double tolerance,
                   double min_visible_share);

// Step 2's source: the model surface seen at T_cam_obj in a width x height image through K,
// in the object frame (metres), spread evenly over the render's pixels (row-major) down to
// `max_points`. With `scene_depth` (CV_16UC1 mm of that size; empty: none), pixels whose
// scene depth lies more than `tolerance` in front of the model are occluded and left out.
icp::Points visible_model_points(const render::Renderer& model, const Eigen::Matrix4d& T_cam_obj,
                                 const Eigen::Matrix3d& K, int width, int height, const cv::Mat& scene_depth,
                                 double tolerance, int max_points);

// Each pose refined by steps 1-3. `check` renders the steps' depth comparisons (a coarse
// mesh is enough), `model` the ICP source surface. `scene_depth` HxW CV_16UC1 millimetres
// (0 = none); K the camera. `threads` <= 0: all cores; the result does not depend on it.
std::vector<DepthRefinement> refine_depth(const render::Renderer& check, const render::Renderer& model,
                                          const std::vector<Eigen::Matrix4d>& T_cam_obj, const Eigen::Matrix3d& K,
                                          const cv::Mat& scene_depth, const DepthRefineOptions& options, int threads);

}  // namespace posemotion::pose
