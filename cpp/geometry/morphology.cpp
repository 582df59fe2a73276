#include "geometry/morphology.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace posemotion::geometry {
namespace {

void check(const cv::Mat& image, int type, const char* what, int radius) {
  if (image.type() != type || image.dims != 2)
    throw std::invalid_argument(std::string(what) + ": expected a 2-D " + (type == CV_8U ? "CV_8U" : "CV_64F") +
                                " image");
  if (radius < 0) throw std::invalid_argument("radius: must be >= 0, got " + std::to_string(radius));
}

// A square larger than the image reaches nothing more: clamped so that a huge radius
// neither allocates a huge kernel nor overflows 2 radius + 1.
cv::Mat square(const cv::Mat& image, int radius) {
  const int r = std::min(radius, std::max(image.rows, image.cols));
  return cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1));
}

}  // namespace

void dilate_mask(const cv::Mat& mask, int radius, cv::Mat& out) {
  check(mask, CV_8U, "mask", radius);
  out.create(mask.size(), CV_8U);
  if (mask.empty()) return;
  cv::Mat binary;
  cv::compare(mask, 0, binary, cv::CMP_NE);  // 255 where set
  if (radius > 0) cv::dilate(binary, binary, square(mask, radius), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
  binary.convertTo(out, CV_8U, 1.0 / 255.0);
}

void max_filter(const cv::Mat& image, int radius, cv::Mat& out) {
  check(image, CV_64F, "image", radius);
  out.create(image.size(), CV_64F);
  if (image.empty()) return;
  // cv::dilate's default border value leaves the pixels outside the image out of the maximum.
  cv::dilate(image, out, square(image, radius));
}

}  // namespace posemotion::geometry
