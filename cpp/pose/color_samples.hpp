#pragma once
// The colour check (color_check.hpp) from surface samples taken once per template set.
//
// Rendering the model at every hypothesis costs about 40 us even at a quarter of the
// resolution, almost all of it per face, and a frame checks hundreds of hypotheses. The
// hypotheses of one template set differ from its training pose by a rotation about the
// viewing ray (the roll of eq. 3.6-3.9), a shift across the image and a distance, which
// change neither which surface is seen (up to the few degrees of perspective off the
// optical axis) nor its hue and saturation (the headlight shading scales all three
// channels alike). So the template's training render is sampled once: evenly spread
// silhouette pixels, lifted to object-frame points with their hue and saturation. A
// hypothesis then projects its template's points and compares the scene's colours there
// with the pairwise rule of color_check.hpp, over the points that fall inside the image
// (0 when none does), as the render-based check compares the silhouette inside the image.
#include <Eigen/Core>
#include <cstdint>
#include <mutex>
#include <opencv2/core.hpp>
#include <unordered_map>
#include <vector>

#include "pose/color_check.hpp"
#include "render/renderer.hpp"

namespace posemotion::pose {

struct ColorSamples {
  std::vector<Eigen::Vector3d> points_obj;  // object frame, metres
  std::vector<float> hue;                   // degrees, [0, 360)
  std::vector<float> saturation;            // (max - min) / max
};

// Up to `samples` evenly spread silhouette pixels of the colour render at T_cam_obj
// (options of the colour check: shaded, back faces culled when the mesh allows) in a
// `width` x `height` image; none when the model is not in the image.
ColorSamples sample_surface_colors(const render::Renderer& renderer, const Eigen::Matrix4d& T_cam_obj,
                                   const render::Intrinsics& K, int width, int height, int samples);

// Share of the samples projected by T_cam_obj into the image whose scene colour agrees
// (0 when no sample lands in the image). `scene_rgb`: HxWx3 CV_8UC3 RGB.
double sampled_color_agreement(const ColorSamples& samples, const Eigen::Matrix4d& T_cam_obj,
                               const render::Intrinsics& K, const cv::Mat& scene_rgb, const ColorCheckOptions& options);

// The samples of each template set of one model, taken on first use and kept.
// Thread-safe. `options.resolution` is the scale of the training render they are taken
// from (0.5: a quarter of the pixels).
class ColorSampleBank {
 public:
  // Throws std::invalid_argument (validate_color_check) for bad options.
  ColorSampleBank(const render::Renderer& renderer, const ColorCheckOptions& options);

  // The agreement of each hypothesis k: the samples of template set `template_ids[k]`
  // (learnt at T_train[k] with the camera K_train[k], whose image is taken as
  // 2 (cx + 1/2) x 2 (cy + 1/2) pixels, rendered at options.resolution) placed at
  // T_cam_obj[k] in the scene. Samples of
  // sets not yet held are taken first. Both steps run on `threads` threads (<= 0: all);
  // the result does not depend on it. Throws std::invalid_argument on mismatched sizes, a
  // pose or camera with NaN or infinite entries, or a scene that is not CV_8UC3.
  std::vector<double> agreements(const std::vector<int64_t>& template_ids, const std::vector<Eigen::Matrix4d>& T_train,
                                 const std::vector<render::Intrinsics>& K_train,
                                 const std::vector<Eigen::Matrix4d>& T_cam_obj, const render::Intrinsics& K,
                                 const cv::Mat& scene_rgb, int threads);

  size_t size() const;
  const ColorCheckOptions& options() const { return options_; }

 private:
  const render::Renderer& renderer_;
  ColorCheckOptions options_;
  mutable std::mutex mutex_;
  std::unordered_map<int64_t, ColorSamples> held_;  // node-based: pointers survive insertions
};

}  // namespace posemotion::pose
