#pragma once
// The colour check of pose hypotheses: the hue of a render of the model at each hypothesis
// against the scene's, at evenly spread pixels of the rendered silhouette. Many hypotheses of
// one model are checked in one call on several threads (each render is independent).
//
// A pixel pair agrees when both colours are unsaturated (saturation below `grey_saturation`:
// grey, white or black) or both are saturated with hues within `hue_tolerance_deg`. Hue and
// saturation are OpenCV's HSV (RGB2HSV on float input: S = (max - min) / max).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "render/renderer.hpp"

namespace posemotion::pose {

struct ColorCheckOptions {
  int samples = 200;                // silhouette pixels compared per hypothesis (evenly spread)
  double grey_saturation = 0.25;    // below: unsaturated
  double hue_tolerance_deg = 30.0;  // largest hue difference of two saturated colours that agree
  // Scale of the render against the scene, in (0, 1]: 0.5 renders a quarter of the pixels.
  // A sample at render pixel x (likewise y) reads scene pixel floor((x + 0.5) / resolution),
  // one of the scene pixels the render pixel covers.
  double resolution = 1.0;
};

// Throws std::invalid_argument naming the field for samples < 1, a saturation outside (0, 1],
// a tolerance outside (0, 180] or a resolution outside (0, 1].
void validate_color_check(const ColorCheckOptions& options);

// Share of the sampled silhouette pixels whose colours agree, per pose (0 where the model is
// not in the image). `scene_rgb`: HxWx3 CV_8UC3 RGB. The renders are those of the checks:
// colour, shaded, no normals, back faces culled when the mesh allows. `threads` <= 0: all
// cores. The result does not depend on `threads`.
std::vector<double> color_agreements(const render::Renderer& renderer, const std::vector<Eigen::Matrix4d>& T_cam_obj,
                                     const render::Intrinsics& K, const cv::Mat& scene_rgb,
                                     const ColorCheckOptions& options, int threads);

// The render options of the colour check for a width x height image: colour, shaded, no
// normals, back faces culled when the mesh allows.
render::RenderOptions color_render_options(int width, int height);

// Crop indices (row-major) of up to `samples` pixels of r's silhouette, evenly spread over
// the silhouette in row-major order (all of them when it has fewer).
std::vector<int> spread_silhouette(const render::RenderResult& r, int samples);

// OpenCV's hue (degrees, [0, 360); 0 for greys) and saturation ((max - min) / max) of 8-bit
// RGB colours, by COLOR_RGB2HSV on float input at 0..255: H and S do not depend on the
// input's scale, and OpenCV's FLT_EPSILON guard shifts the hue 255 times less than at 0..1.
void hue_saturation(const std::vector<cv::Vec3b>& rgb, std::vector<float>& hue, std::vector<float>& saturation);

// Whether two colours, given as hue (degrees) and saturation, agree (the rule above).
inline bool colors_agree(float hue_a, float saturation_a, float hue_b, float saturation_b,
                         const ColorCheckOptions& options) {
  const bool grey_a = saturation_a < options.grey_saturation, grey_b = saturation_b < options.grey_saturation;
  if (grey_a || grey_b) return grey_a && grey_b;
  double dh = std::abs(static_cast<double>(hue_a) - static_cast<double>(hue_b));
  dh = std::min(dh, 360.0 - dh);
  return dh < options.hue_tolerance_deg;
}

// The agreement of (N, 3) RGB pixel pairs (the definition above; 0 for none).
double color_agreement(const std::vector<cv::Vec3b>& scene, const std::vector<cv::Vec3b>& model,
                       const ColorCheckOptions& options);

}  // namespace posemotion::pose
