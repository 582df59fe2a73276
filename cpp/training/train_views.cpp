#include "training/train_views.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "geometry/parallel_for.hpp"
#include "geometry/rigid.hpp"

namespace posemotion::training {
namespace {

// Copies a crop (h x w x channels, row-major) into `dst` at (dx, dy).
template <typename T>
void paste(const std::vector<T>& crop, int w, int h, int channels, cv::Mat& dst, int dx, int dy) {
  for (int y = 0; y < h; ++y) {
    std::copy_n(crop.data() + static_cast<size_t>(y) * static_cast<size_t>(w * channels),
                static_cast<size_t>(w * channels), dst.ptr<T>(dy + y) + static_cast<size_t>(dx * channels));
  }
}

struct Slot {
  std::optional<linemod::TemplateSet> set;
  std::string skipped;
};

// Render one view and train its template set (what add_template does, on this thread).
void train_one(const linemod::Settings& settings, const render::Renderer& renderer, const std::string& class_id,
               const render::Intrinsics& K, const Eigen::Matrix4d& T, const TrainOptions& o, Slot& slot) {
  const render::RenderResult r = renderer.render(T, K, o.render);
  if (r.width == 0 || r.height == 0) {
    slot.skipped = "object not visible";
    return;
  }
  const int W = r.image_width, H = r.image_height;
  const int px0 = std::max(0, r.x0 - o.pad_px), py0 = std::max(0, r.y0 - o.pad_px);
  const int px1 = std::min(W, r.x0 + r.width + o.pad_px), py1 = std::min(H, r.y0 + r.height + o.pad_px);
  cv::Mat color(py1 - py0, px1 - px0, CV_8UC3, cv::Scalar::all(0));
  cv::Mat mask(py1 - py0, px1 - px0, CV_8U, cv::Scalar::all(0));
  cv::Mat depth(py1 - py0, px1 - px0, CV_16U, cv::Scalar::all(0));
  paste(r.color, r.width, r.height, 3, color, r.x0 - px0, r.y0 - py0);
  paste(r.mask, r.width, r.height, 1, mask, r.x0 - px0, r.y0 - py0);
  paste(r.depth_mm, r.width, r.height, 1, depth, r.x0 - px0, r.y0 - py0);
  Eigen::Matrix3d Kc;
  Kc << K.fx, K.skew, K.cx - px0, 0.0, K.fy, K.cy - py0, 0.0, 0.0, 1.0;
  const linemod::Frame frame{color, depth, Kc};
  try {
    linemod::validate_frame(frame, settings, &mask);
    slot.set = linemod::train_template_set(settings, class_id, frame, mask);
    slot.set->has_pose = true;
    slot.set->T_cam_obj = T;
  } catch (const std::invalid_argument& e) {  // too few features, mask too small: skip the view
    slot.set.reset();
    slot.skipped = e.what();
  }
}

}  // namespace

std::vector<ViewOutcome> train_views(linemod::Detector& detector, const render::Renderer& renderer,
                                     const std::string& class_id, const render::Intrinsics& K,
                                     const std::vector<Eigen::Matrix4d>& views, const TrainOptions& options) {
  if (class_id.empty()) throw std::invalid_argument("class_id: must not be empty");
  if (options.pad_px < 0) throw std::invalid_argument("pad_px: must be >= 0");
  render::validate_options(options.render);
  render::validate_intrinsics(K);
  std::vector<Eigen::Matrix4d> poses(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    poses[i] = geometry::validate_rigid(views[i], "views[" + std::to_string(i) + "]");
  }
  TrainOptions o = options;
  o.render.normals = false;  // training uses colour, depth and mask only
  o.render.color = true;
  const int threads = geometry::resolve_thread_count(options.threads, poses.size());
  // Views run in parallel: feature extraction itself stays on one thread per view (the
  // result does not depend on the split; nesting pools would only oversubscribe).
  linemod::Settings settings = detector.settings();
  if (threads > 1) settings.num_threads = 1;

  std::vector<Slot> slots(poses.size());
  geometry::parallel_for_index(poses.size(), threads,
                               [&](size_t i) { train_one(settings, renderer, class_id, K, poses[i], o, slots[i]); });

  // Append in view order: ids do not depend on which thread finished first.
  std::vector<ViewOutcome> out(poses.size());
  for (size_t i = 0; i < slots.size(); ++i) {
    if (slots[i].set) {
      detector.add_loaded_set(std::move(*slots[i].set));
      out[i].template_id = detector.num_templates() - 1;
    } else {
      out[i].skipped = std::move(slots[i].skipped);
    }
  }
  return out;
}

}  // namespace posemotion::training
