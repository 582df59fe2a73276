// Colour-gradient modality (report section 3.3.1; Hinterstoisser et al. TPAMI 2012, sec. 2.1).
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "linemod/quantize.hpp"

namespace posemotion::linemod {
namespace {

// 16-bin quantization of the gradient angle folded to 8 bins (OpenCV's "& 7"): bin k covers
// [22.5 k - 11.25, 22.5 k + 11.25) modulo 180 degrees. Done exactly with cross products against
// the 8 bin boundaries instead of an atan.
struct BinBoundaries {
  float c[8], s[8];
  BinBoundaries() {
    for (int k = 0; k < 8; ++k) {
      const double beta = (11.25 + 22.5 * k) * M_PI / 180.0;
      c[k] = static_cast<float>(std::cos(beta));
      s[k] = static_cast<float>(std::sin(beta));
    }
  }
};

inline int exact_bin(int gx, int gy, const BinBoundaries& b) {
  if (gy < 0 || (gy == 0 && gx < 0)) { gx = -gx; gy = -gy; }  // fold to [0, 180)
  const float fx = static_cast<float>(gx), fy = static_cast<float>(gy);
  int count = 0;
  for (int k = 0; k < 8; ++k) count += (b.c[k] * fy > b.s[k] * fx) ? 1 : 0;
  return count & 7;
}

}  // namespace

Quantized quantize_gradients(const cv::Mat& rgb, const Settings& s, bool training) {
  CV_Assert(rgb.type() == CV_8UC3);
  const int H = rgb.rows, W = rgb.cols;
  cv::Mat smoothed, sx, sy;
  // OpenCV's cv::linemod: 7x7 Gaussian and 3x3 Sobel, both with replicated borders.
  cv::GaussianBlur(rgb, smoothed, cv::Size(7, 7), 0, 0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, sx, CV_16S, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, sy, CV_16S, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);

  // Strongest channel per pixel. Storage is RGB, so B (index 2) wins ties first, then G.
  cv::Mat gx(H, W, CV_16S), gy(H, W, CV_16S), mag(H, W, CV_32S);
  const int nt = s.num_threads;
#pragma omp parallel for num_threads(nt) if (nt > 1) schedule(static)
  for (int r = 0; r < H; ++r) {
    const int16_t* px = sx.ptr<int16_t>(r);
    const int16_t* py = sy.ptr<int16_t>(r);
    int16_t* ox = gx.ptr<int16_t>(r);
    int16_t* oy = gy.ptr<int16_t>(r);
    int32_t* om = mag.ptr<int32_t>(r);
    for (int c = 0; c < W; ++c) {
      const int16_t* x3 = px + 3 * c;
      const int16_t* y3 = py + 3 * c;
      const int mR = x3[0] * x3[0] + y3[0] * y3[0];
      const int mG = x3[1] * x3[1] + y3[1] * y3[1];
      const int mB = x3[2] * x3[2] + y3[2] * y3[2];
      int ch;
      if (mB >= mG && mB >= mR) ch = 2;
      else if (mG >= mB && mG >= mR) ch = 1;
      else ch = 0;
      ox[c] = x3[ch];
      oy[c] = y3[ch];
      om[c] = ch == 2 ? mB : (ch == 1 ? mG : mR);
    }
  }

  // Unfiltered 8-bin orientation, zero on the outermost rows and columns (as OpenCV does; the
  // zeros vote for bin 0 in the neighbours' majority vote).
  cv::Mat raw(H, W, CV_8U, cv::Scalar(0));
  if (s.opencv_parity) {
    cv::Mat fx, fy, ang, q16;
    gx.convertTo(fx, CV_32F);
    gy.convertTo(fy, CV_32F);
    cv::phase(fx, fy, ang, true);
    ang.convertTo(q16, CV_8U, 16.0 / 360.0);
    for (int r = 1; r < H - 1; ++r) {
      const uint8_t* q = q16.ptr<uint8_t>(r);
      uint8_t* o = raw.ptr<uint8_t>(r);
      for (int c = 1; c < W - 1; ++c) o[c] = q[c] & 7;
    }
  } else {
    static const BinBoundaries bounds;
#pragma omp parallel for num_threads(nt) if (nt > 1) schedule(static)
    for (int r = 1; r < H - 1; ++r) {
      const int16_t* x = gx.ptr<int16_t>(r);
      const int16_t* y = gy.ptr<int16_t>(r);
      uint8_t* o = raw.ptr<uint8_t>(r);
      for (int c = 1; c < W - 1; ++c) o[c] = static_cast<uint8_t>(exact_bin(x[c], y[c], bounds));
    }
  }

  // 3x3 majority vote with packed counters: 4 bits per bin in one uint32 (at most 9 votes per
  // bin, so no carries). A bin with >= 5 votes is unique; adding 3 sets bit 3 of its nibble.
  Quantized out;
  out.bits = cv::Mat(H, W, CV_16U, cv::Scalar(0));
  if (training) {
    out.strength = cv::Mat(H, W, CV_32F, cv::Scalar(0));
    out.angle = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  }
  if (H < 3 || W < 3) return out;
  const float weak_sq = s.weak_threshold * s.weak_threshold;
  const float strong_sq = s.strong_threshold * s.strong_threshold;
#pragma omp parallel for num_threads(nt) if (nt > 1) schedule(static)
  for (int r = 1; r < H - 1; ++r) {
    thread_local std::vector<uint32_t> col;
    col.resize(static_cast<size_t>(W));
    const uint8_t* a = raw.ptr<uint8_t>(r - 1);
    const uint8_t* b = raw.ptr<uint8_t>(r);
    const uint8_t* d = raw.ptr<uint8_t>(r + 1);
    for (int c = 0; c < W; ++c)
      col[c] = (1u << (4 * a[c])) + (1u << (4 * b[c])) + (1u << (4 * d[c]));
    const int32_t* m = mag.ptr<int32_t>(r);
    uint16_t* o = out.bits.ptr<uint16_t>(r);
    for (int c = 1; c < W - 1; ++c) {
      if (!(static_cast<float>(m[c]) > weak_sq)) continue;
      const uint32_t votes = col[c - 1] + col[c] + col[c + 1];
      const uint32_t major = (votes + 0x33333333u) & 0x88888888u;
      if (major) o[c] = static_cast<uint16_t>(1u << (__builtin_ctz(major) >> 2));
    }
    if (training) {
      const int16_t* x = gx.ptr<int16_t>(r);
      const int16_t* y = gy.ptr<int16_t>(r);
      float* st = out.strength.ptr<float>(r);
      float* an = out.angle.ptr<float>(r);
      for (int c = 1; c < W - 1; ++c) {
        if (o[c] && static_cast<float>(m[c]) > strong_sq) st[c] = static_cast<float>(m[c]);
        an[c] = std::atan2(static_cast<float>(y[c]), static_cast<float>(x[c]));
      }
    }
  }
  return out;
}

}  // namespace posemotion::linemod
