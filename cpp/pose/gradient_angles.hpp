#pragma once
// Unquantised gradient orientations of a colour image, for the in-plane roll (report
// section 3.4.3) and the estimator's dense edge score. As LINEMOD's colour-gradient
// modality (Hinterstoisser et al., TPAMI 2012): smoothing, 3x3 Sobel per channel, the
// channel with the largest magnitude wins; but the angle atan2(gy, gx) is kept unquantised.
//
// Smoothing is the 5x5 binomial kernel (1 4 6 4 1)^T (1 4 6 4 1) / 256 (a Gaussian of
// sigma 1). Everything is computed in integers (the smoothed image scaled by 256), so the
// sparse (per pixel) and dense (per region) routes give bit-identical angles.
#include <opencv2/core.hpp>
#include <vector>

namespace posemotion::pose {

// Radius of the window a pixel's orientation depends on: 1 (Sobel) + 2 (smoothing).
constexpr int kGradientRadius = 3;

// Orientation atan2(gy, gx) (radians, y down) at the given pixels of an HxWx3 8-bit
// image. NaN where the magnitude (Sobel units on the smoothed 8-bit image) is below
// `min_magnitude`, or the pixel is within kGradientRadius of the border or outside.
// Many pixels in a small region (a rendered silhouette) are computed by the dense route.
std::vector<double> gradient_angles_at(const cv::Mat& color, const std::vector<cv::Point>& pixels,
                                       double min_magnitude = 10.0);

// The same orientation at every pixel of `roi` (default: the whole image) as a CV_64F
// image of roi's size; NaN where weak or within kGradientRadius of the image border.
// Separable integer filtering: about 30 operations per pixel instead of ~700 per pixel
// of the windowed route. `into`: the output, written in place when it already has the
// result's size and type (e.g. a NumPy buffer), else (re)allocated.
cv::Mat gradient_angle_image(const cv::Mat& color, double min_magnitude = 10.0, cv::Rect roi = cv::Rect(),
                             cv::Mat* into = nullptr);

// The doubled-angle unit vector (cos 2a, sin 2a) of the same orientation a at every pixel
// of `roi` as a CV_32FC2 image (NaN where the angle is; `into` as above): orientations are
// defined modulo pi, and the in-plane roll averages them as such vectors
// (pose/inplane_roll.hpp). From the winning channel's Sobel pair without trigonometry,
// (gx^2 - gy^2, 2 gx gy) / (gx^2 + gy^2); single precision (1e-7, far below the roll's
// resolution) halves the memory the roll search reads at random.
cv::Mat gradient_doubled_image(const cv::Mat& color, double min_magnitude = 10.0, cv::Rect roi = cv::Rect(),
                               cv::Mat* into = nullptr);

}  // namespace posemotion::pose
