#pragma once
// Model-based training (report 3.4): one LINEMOD template set per rendered view of a mesh,
// with the view's pose stored inside the set. The engine of posemotion.train_object.
//
// Each view is rendered (colour with the headlight shading, depth in mm, mask; crop of the
// mask's bounding box plus `pad_px` of background so that Sobel sees the silhouette against
// the background), and a template set is trained from it exactly as Detector::add_template
// would (same validation, same features, pose stored). Views are processed on `threads`
// threads, render and feature extraction of one view on one thread, and the sets are appended
// to the detector in view order once all are done, so ids and templates are the same for any
// thread count.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "linemod/detector.hpp"
#include "render/renderer.hpp"

namespace posemotion::training {

struct TrainOptions {
  render::RenderOptions render;  // image size, culling, shading (normals are never rendered)
  int pad_px = 6;                // background pixels kept around the mask
  int threads = 0;               // <= 0: all hardware threads
};

// What happened to one view: the new template id, or -1 and why it was skipped.
struct ViewOutcome {
  int template_id = -1;
  std::string skipped;
};

// Throws std::invalid_argument ("class_id: ...", "views[i]: ...", "K: ...", "size: ...")
// before any work; per-view failures (object not visible, too few features) are reported in
// the outcome instead.
std::vector<ViewOutcome> train_views(linemod::Detector& detector, const render::Renderer& renderer,
                                     const std::string& class_id, const render::Intrinsics& K,
                                     const std::vector<Eigen::Matrix4d>& views, const TrainOptions& options);

}  // namespace posemotion::training
