// Square-window morphology (cv::dilate) for masks and float images: the verification's
// silhouette ring and the checks that grow a rendered mask by a few pixels.
#pragma once

#include <opencv2/core.hpp>

namespace posemotion::geometry {

// `mask` (CV_8U, any non-zero value counts as set) dilated by a (2 radius + 1)^2 square
// into `out` (CV_8U, 0/1; reallocated unless it already has the mask's size and type).
// Pixels outside the image count as unset; radius 0 copies. Throws std::invalid_argument
// for another type or a negative radius.
void dilate_mask(const cv::Mat& mask, int radius, cv::Mat& out);

// Per pixel, the maximum of `image` (CV_64F) over the (2 radius + 1)^2 square around it
// into `out` (CV_64F; reallocated unless it already has the image's size and type); pixels
// outside the image take no part. Throws std::invalid_argument for another type or a
// negative radius.
void max_filter(const cv::Mat& image, int radius, cv::Mat& out);

}  // namespace posemotion::geometry
