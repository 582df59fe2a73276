#pragma once
// Quantization of the three modalities into per-pixel label bits (report section 3.3.1-3.3.3).
#include <opencv2/core.hpp>

#include "linemod/types.hpp"

namespace posemotion::linemod {

// A quantized modality image. `bits` is CV_16U with bit b set when the pixel has label b
// (at most one bit before spreading; 0 = no label). For training, `strength` (CV_32F, 0 = not a
// feature candidate) ranks candidates and `angle` (CV_32F, radians) is the unquantized direction.
struct Quantized {
  cv::Mat bits;
  cv::Mat strength;
  cv::Mat angle;
};

// Colour gradients of an RGB image: 7x7 Gaussian, 3x3 Sobel per channel, the channel of largest
// squared magnitude (ties prefer B, then G, then R, which is OpenCV's order on BGR input),
// direction folded to 8 bins of 22.5 degrees over 180 degrees, kept when |g| > weak threshold
// and at least 5 of the 3x3 neighbours agree. Border pixels are unlabelled (as in OpenCV).
// Parity mode computes the angle with cv::phase (OpenCV's approximate atan) so that bins agree
// bit for bit with cv::linemod; the default mode bins exactly, without any atan.
// All three: with `bits`, the labels are written into *bits (its buffer reused when the size
// matches, as matching does frame after frame) and the result's `bits` shares it.
Quantized quantize_gradients(const cv::Mat& rgb, const Settings& s, bool training, cv::Mat* bits = nullptr);

// Surface normals from depth (mm) with focal lengths fx, fy and principal point cx, cy in
// pixels of this image: labels 0-7 are the azimuth of the normal in the image plane (45-degree
// bins) for normals tilted more than 20 degrees from the optical axis, label 8 the near-frontal
// normals. Pixels with no depth, beyond max_depth_mm or across a depth jump larger than
// depth_jump_mm (the depth-discontinuity cut) are unlabelled.
Quantized quantize_normals(const cv::Mat& depth_mm, double fx, double fy, double cx, double cy, const Settings& s,
                           bool training, cv::Mat* bits = nullptr);

// Colour names: each pixel's colour (sRGB) converted to CIELab (D65) and mapped to the nearest
// of 11 basic colour names (Berlin & Kay): chromatic pixels (chroma >= 15) to the nearest of
// red, orange, yellow, green, blue, purple, pink, brown; low-chroma pixels to the nearest of
// black, gray, white by lightness. The mapping is tabulated once over RGB at 5 bits/channel.
Quantized quantize_color_names(const cv::Mat& rgb, const Settings& s, bool training, cv::Mat* bits = nullptr);

// Internal to the quantizers: the H x W CV_16U label image, written into *reuse (its buffer kept
// when the size matches) when given, else newly allocated; all zero when `zero` (the
// quantizers that label only some pixels).
inline cv::Mat label_image(int H, int W, cv::Mat* reuse, bool zero) {
  cv::Mat m;
  if (reuse) {
    reuse->create(H, W, CV_16U);
    m = *reuse;
  } else {
    m.create(H, W, CV_16U);
  }
  if (zero) m.setTo(0);
  return m;
}

// Names of the colour-name labels, index = label.
const char* color_name(int label);

}  // namespace posemotion::linemod
