#include "pose/gradient_angles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/parallel_for.hpp"

namespace posemotion::pose {
namespace {

constexpr int kBinomial[5] = {1, 4, 6, 4, 1};  // sums to 16; 5x5 kernel sums to 256
constexpr int R = kGradientRadius;
// Regions of at least this many pixels are computed in bands on two threads.
constexpr int kParallelMinPixels = 100000;

void check_color(const cv::Mat& color) {
  if (color.empty() || color.type() != CV_8UC3) {
    throw std::invalid_argument("color: expected an HxWx3 uint8 image");
  }
}

void check_magnitude(double min_magnitude) {
  if (!std::isfinite(min_magnitude) || min_magnitude < 0.0) {
    throw std::invalid_argument("min_magnitude: must be finite and >= 0, got " + std::to_string(min_magnitude));
  }
}

// Threshold on the squared magnitude in the integer scale (smoothed image x 256).
int64_t magnitude2_threshold(double min_magnitude) {
  const double t = std::ceil(min_magnitude * min_magnitude * 65536.0);
  return t > 9e18 ? std::numeric_limits<int64_t>::max() : static_cast<int64_t>(t);
}

// The winning channel's integer Sobel pair (bx, by): the first channel with the strictly
// largest magnitude (as the windowed route always did); false below the threshold.
bool winner(const int gx[3], const int gy[3], int64_t min_mag2, int* bx, int* by) {
  int64_t best = -1;
  for (int c = 0; c < 3; ++c) {
    const int64_t m2 = int64_t{gx[c]} * gx[c] + int64_t{gy[c]} * gy[c];
    if (m2 > best) {
      best = m2;
      *bx = gx[c];
      *by = gy[c];
    }
  }
  return best >= min_mag2;
}

// Angle from the three channels' integer Sobel responses; NaN below the threshold.
double angle_of(const int gx[3], const int gy[3], int64_t min_mag2) {
  int bx = 0, by = 0;
  return winner(gx, gy, min_mag2, &bx, &by) ? std::atan2(static_cast<double>(by), static_cast<double>(bx))
                                            : std::numeric_limits<double>::quiet_NaN();
}

// Smoothed value (x 256) of channel c at (x, y); all of the 5x5 window inside the image.
int smoothed(const cv::Mat& img, int x, int y, int c) {
  int acc = 0;
  for (int j = -2; j <= 2; ++j) {
    const uint8_t* row = img.ptr<uint8_t>(y + j);
    int racc = 0;
    for (int i = -2; i <= 2; ++i) racc += kBinomial[i + 2] * row[3 * (x + i) + c];
    acc += kBinomial[j + 2] * racc;
  }
  return acc;
}

double angle_at_pixel(const cv::Mat& img, cv::Point p, int64_t min_mag2) {
  int gx[3], gy[3];
  for (int c = 0; c < 3; ++c) {
    int s[3][3];
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) s[dy + 1][dx + 1] = smoothed(img, p.x + dx, p.y + dy, c);
    gx[c] = (s[0][2] + 2 * s[1][2] + s[2][2]) - (s[0][0] + 2 * s[1][0] + s[2][0]);
    gy[c] = (s[2][0] + 2 * s[2][1] + s[2][2]) - (s[0][0] + 2 * s[0][1] + s[0][2]);
  }
  return angle_of(gx, gy, min_mag2);
}

bool interior(const cv::Mat& img, cv::Point p) {
  return p.x >= R && p.y >= R && p.x < img.cols - R && p.y < img.rows - R;
}

// The orientations of the rows [band_y0, band_y1) of `roi` into `angles` (roi's size,
// NaN-filled) or their doubled-angle vectors into `doubled` (CV_32FC2, likewise): one of them.
void angle_band(const cv::Mat& color, int64_t min_mag2, const cv::Rect& roi, int band_y0, int band_y1, cv::Mat* angles,
                cv::Mat* doubled) {
  static_assert(sizeof(float) == 4, "CV_32FC2 rows are float pairs");
  // Pixels whose orientation is defined, in image coordinates.
  const int x0 = std::max(roi.x, R), x1 = std::min(roi.x + roi.width, color.cols - R);
  const int y0 = std::max(band_y0, R), y1 = std::min(band_y1, color.rows - R);
  if (x0 >= x1 || y0 >= y1) return;
  // Smoothed image (x 256) on the band [x0-1, x1+1) x [y0-1, y1+1): horizontal then vertical.
  const int sx0 = x0 - 1, sw = (x1 - x0) + 2, sy0 = y0 - 1, sh = (y1 - y0) + 2;
  cv::Mat horiz(sh + 4, 3 * sw, CV_32S);  // rows sy0-2 .. sy0+sh+1
  for (int r = 0; r < sh + 4; ++r) {
    const uint8_t* src = color.ptr<uint8_t>(sy0 - 2 + r);
    int* dst = horiz.ptr<int>(r);
    for (int k = 0; k < 3 * sw; ++k) {
      const int base = 3 * sx0 + k;  // channel-interleaved: neighbours are 3 apart
      dst[k] = src[base - 6] + 4 * src[base - 3] + 6 * src[base] + 4 * src[base + 3] + src[base + 6];
    }
  }
  cv::Mat smooth(sh, 3 * sw, CV_32S);
  for (int r = 0; r < sh; ++r) {
    const int *a = horiz.ptr<int>(r), *b = horiz.ptr<int>(r + 1), *c = horiz.ptr<int>(r + 2),
              *d = horiz.ptr<int>(r + 3), *e = horiz.ptr<int>(r + 4);
    int* dst = smooth.ptr<int>(r);
    for (int k = 0; k < 3 * sw; ++k) dst[k] = a[k] + 4 * b[k] + 6 * c[k] + 4 * d[k] + e[k];
  }
  for (int y = y0; y < y1; ++y) {
    const int r = y - sy0;
    const int *up = smooth.ptr<int>(r - 1), *mid = smooth.ptr<int>(r), *down = smooth.ptr<int>(r + 1);
    double* dst = angles ? angles->ptr<double>(y - roi.y) : nullptr;
    float* dbl = doubled ? doubled->ptr<float>(y - roi.y) : nullptr;
    for (int x = x0; x < x1; ++x) {
      const int k = 3 * (x - sx0);
      int gx[3], gy[3];
      for (int c = 0; c < 3; ++c) {
        const int l = k - 3 + c, m = k + c, rr = k + 3 + c;
        gx[c] = (up[rr] + 2 * mid[rr] + down[rr]) - (up[l] + 2 * mid[l] + down[l]);
        gy[c] = (down[l] + 2 * down[m] + down[rr]) - (up[l] + 2 * up[m] + up[rr]);
      }
      int bx = 0, by = 0;
      if (!winner(gx, gy, min_mag2, &bx, &by)) continue;
      if (dst) dst[x - roi.x] = std::atan2(static_cast<double>(by), static_cast<double>(bx));
      if (dbl) {
        // (cos 2a, sin 2a) of a = atan2(by, bx) as (bx^2 - by^2, 2 bx by) / (bx^2 + by^2);
        // a zero gradient (only with min_magnitude 0) has the angle atan2(0, 0) = 0.
        const double fx = bx, fy = by, m2 = fx * fx + fy * fy;
        dbl[2 * (x - roi.x)] = static_cast<float>(m2 > 0 ? (fx * fx - fy * fy) / m2 : 1.0);
        dbl[2 * (x - roi.x) + 1] = static_cast<float>(m2 > 0 ? 2.0 * fx * fy / m2 : 0.0);
      }
    }
  }
}

// The angle image (doubled = false) or the doubled-angle image of `roi`, in *into if given.
cv::Mat orientation_image(const cv::Mat& color, double min_magnitude, cv::Rect roi, bool doubled, cv::Mat* into) {
  check_color(color);
  check_magnitude(min_magnitude);
  const cv::Rect full(0, 0, color.cols, color.rows);
  if (roi.area() == 0 && roi.width == 0 && roi.height == 0) roi = full;
  if (roi.width <= 0 || roi.height <= 0 || (roi & full) != roi) {
    throw std::invalid_argument("roi: must be a non-empty rectangle inside the " + std::to_string(color.cols) + "x" +
                                std::to_string(color.rows) + " image");
  }
  const int64_t min_mag2 = magnitude2_threshold(min_magnitude);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  cv::Mat local;
  cv::Mat& out = into ? *into : local;
  out.create(roi.size(), doubled ? CV_32FC2 : CV_64FC1);  // keeps a buffer of that size and type
  out.setTo(cv::Scalar::all(nan));
  // Bands of rows on the cores for a large region (a whole frame: about 10 ms on one core
  // for the angles, mostly atan2). The arithmetic is in integers, so a band gives the same
  // values as the whole region.
  const int bands = roi.area() >= kParallelMinPixels ? geometry::resolve_thread_count(0, 2) : 1;
  geometry::parallel_for_index(static_cast<size_t>(bands), bands, [&](size_t b) {
    const int from = roi.y + static_cast<int>(b) * roi.height / bands;
    const int to = roi.y + static_cast<int>(b + 1) * roi.height / bands;
    angle_band(color, min_mag2, roi, from, to, doubled ? nullptr : &out, doubled ? &out : nullptr);
  });
  return out;
}

}  // namespace

cv::Mat gradient_angle_image(const cv::Mat& color, double min_magnitude, cv::Rect roi, cv::Mat* into) {
  return orientation_image(color, min_magnitude, roi, false, into);
}

cv::Mat gradient_doubled_image(const cv::Mat& color, double min_magnitude, cv::Rect roi, cv::Mat* into) {
  return orientation_image(color, min_magnitude, roi, true, into);
}

std::vector<double> gradient_angles_at(const cv::Mat& color, const std::vector<cv::Point>& pixels,
                                       double min_magnitude) {
  check_color(color);
  check_magnitude(min_magnitude);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> angles(pixels.size(), nan);
  // Bounding box of the interior pixels: dense when the pixels fill a good part of it
  // (a silhouette), windowed otherwise (63 scattered features).
  int bx0 = color.cols, by0 = color.rows, bx1 = -1, by1 = -1;
  size_t n_inside = 0;
  for (const cv::Point& p : pixels) {
    if (!interior(color, p)) continue;
    ++n_inside;
    bx0 = std::min(bx0, p.x), by0 = std::min(by0, p.y), bx1 = std::max(bx1, p.x), by1 = std::max(by1, p.y);
  }
  if (n_inside == 0) return angles;
  const double box_area = double(bx1 - bx0 + 1) * double(by1 - by0 + 1);
  // The windowed route costs ~25x a dense pixel (9 windows of 25 taps vs ~40 ops).
  if (n_inside >= 64 && 25.0 * double(n_inside) > box_area) {
    const cv::Rect box(bx0, by0, bx1 - bx0 + 1, by1 - by0 + 1);
    const cv::Mat dense = gradient_angle_image(color, min_magnitude, box);
    for (size_t k = 0; k < pixels.size(); ++k) {
      if (interior(color, pixels[k])) angles[k] = dense.at<double>(pixels[k].y - box.y, pixels[k].x - box.x);
    }
    return angles;
  }
  const int64_t min_mag2 = magnitude2_threshold(min_magnitude);
  for (size_t k = 0; k < pixels.size(); ++k) {
    if (interior(color, pixels[k])) angles[k] = angle_at_pixel(color, pixels[k], min_mag2);
  }
  return angles;
}

}  // namespace posemotion::pose
