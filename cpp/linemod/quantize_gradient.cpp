// Colour-gradient modality (report section 3.3.1; Hinterstoisser et al. TPAMI 2012, sec. 2.1).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <immintrin.h>
#include <opencv2/imgproc.hpp>

#include "geometry/cpu_features.hpp"
#include "linemod/parallel.hpp"
#include "linemod/quantize.hpp"
#include "linemod/scratch.hpp"

namespace posemotion::linemod {

namespace {

// Row kernels written branch-free on planar data so that the compiler vectorises them; built
// for AVX2 and for the baseline (SSE2) with run-time selection (GCC function multi-versioning).
#define PM_CLONES __attribute__((target_clones("avx2", "default")))

// Strongest channel (ties prefer B, then G, as OpenCV does on BGR input).
PM_CLONES void select_row(const int16_t* __restrict xR, const int16_t* __restrict xG, const int16_t* __restrict xB,
                          const int16_t* __restrict yR, const int16_t* __restrict yG, const int16_t* __restrict yB,
                          int W, int16_t* __restrict bx, int16_t* __restrict by, int32_t* __restrict mag) {
  for (int c = 0; c < W; ++c) {
    const int32_t r0 = xR[c], r1 = yR[c], g0 = xG[c], g1 = yG[c], b0 = xB[c], b1 = yB[c];
    const int32_t mR = r0 * r0 + r1 * r1, mG = g0 * g0 + g1 * g1, mB = b0 * b0 + b1 * b1;
    const int32_t m = std::max(mB, std::max(mG, mR));
    // B when it is the maximum, else G when it is, else R
    const int32_t sx = mB == m ? b0 : (mG == m ? g0 : r0);
    const int32_t sy = mB == m ? b1 : (mG == m ? g1 : r1);
    bx[c] = static_cast<int16_t>(sx);
    by[c] = static_cast<int16_t>(sy);
    mag[c] = m;
  }
}

// Bin k covers [22.5 k - 11.25, 22.5 k + 11.25) modulo 180 degrees: count the boundaries below
// the angle folded into [0, 90] (tan of 11.25, 33.75, 56.25, 78.75 degrees) and mirror it when
// gx and gy have opposite signs. Exact: no atan.
PM_CLONES void bin_row(const int16_t* bx, const int16_t* by, int W, uint8_t* out) {
  const float t1 = 0.19891237f, t2 = 0.66817864f, t3 = 1.49660576f, t4 = 5.02733949f;
  for (int c = 0; c < W; ++c) {
    const int x = bx[c], y = by[c];
    const float ax = static_cast<float>(x < 0 ? -x : x), ay = static_cast<float>(y < 0 ? -y : y);
    const int q = (ay > t1 * ax) + (ay > t2 * ax) + (ay > t3 * ax) + (ay > t4 * ax);
    const bool mirrored = ((x < 0) & (y > 0)) | ((x > 0) & (y < 0));
    out[c] = static_cast<uint8_t>((mirrored ? 8 - q : q) & 7);
  }
}

// 3x3 majority vote with packed counters: 4 bits per bin in one uint32 (at most 9 votes per
// bin, so no carries). A bin with >= 5 votes is unique; adding 3 sets bit 3 of its nibble.
PM_CLONES void vote_row(const uint8_t* a, const uint8_t* b, const uint8_t* d, const int32_t* mag, int W,
                        int32_t weak_sq_floor, uint32_t* col, uint16_t* out) {
  for (int c = 0; c < W; ++c) col[c] = (1u << (4 * a[c])) + (1u << (4 * b[c])) + (1u << (4 * d[c]));
  for (int c = 1; c < W - 1; ++c) {
    const uint32_t votes = col[c - 1] + col[c] + col[c + 1];
    const uint32_t major = (votes + 0x33333333u) & 0x88888888u;  // one bit 4k+3 set, or none
    // k from the bit position: major >> 3 is 2^(4k), whose float exponent is 4k.
    const float f = static_cast<float>(static_cast<int32_t>(major >> 3));
    int32_t e;
    std::memcpy(&e, &f, sizeof e);
    const int k = ((e >> 23) - 127) >> 2;
    const bool keep = (major != 0) & (mag[c] > weak_sq_floor);
    out[c] = static_cast<uint16_t>(keep ? (1u << (k & 7)) : 0u);
  }
}

// One output pixel of the vote (scalar form of vote_row's loop body).
inline uint16_t vote_pixel(uint32_t votes, int32_t mag, int32_t weak_sq_floor) {
  const uint32_t major = (votes + 0x33333333u) & 0x88888888u;
  const float f = static_cast<float>(static_cast<int32_t>(major >> 3));
  int32_t e;
  std::memcpy(&e, &f, sizeof e);
  const int k = ((e >> 23) - 127) >> 2;
  const bool keep = (major != 0) & (mag > weak_sq_floor);
  return static_cast<uint16_t>(keep ? (1u << (k & 7)) : 0u);
}

// vote_row with AVX2 intrinsics, 8 pixels per step (the packed counters in 32-bit lanes, the
// nibble index from the float exponent as above); identical output.
__attribute__((target("avx2"))) inline __m256i nibble_votes(const uint8_t* p) {
  const __m256i x = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)));
  return _mm256_sllv_epi32(_mm256_set1_epi32(1), _mm256_slli_epi32(x, 2));
}

__attribute__((target("avx2"))) void vote_row_avx2(const uint8_t* a, const uint8_t* b, const uint8_t* d,
                                                   const int32_t* mag, int W, int32_t weak_sq_floor, uint16_t* out) {
  const __m256i three = _mm256_set1_epi32(0x33333333), eights = _mm256_set1_epi32(static_cast<int>(0x88888888u));
  const __m256i one = _mm256_set1_epi32(1), bias = _mm256_set1_epi32(127), weak = _mm256_set1_epi32(weak_sq_floor);
  const __m256i zero = _mm256_setzero_si256();
  int c = 1;
  for (; c + 8 <= W - 1; c += 8) {
    __m256i votes = _mm256_setzero_si256();
    for (int dc = -1; dc <= 1; ++dc) {
      votes = _mm256_add_epi32(votes, nibble_votes(a + c + dc));
      votes = _mm256_add_epi32(votes, nibble_votes(b + c + dc));
      votes = _mm256_add_epi32(votes, nibble_votes(d + c + dc));
    }
    const __m256i major = _mm256_and_si256(_mm256_add_epi32(votes, three), eights);
    const __m256 f = _mm256_cvtepi32_ps(_mm256_srli_epi32(major, 3));
    const __m256i k = _mm256_srai_epi32(_mm256_sub_epi32(_mm256_srli_epi32(_mm256_castps_si256(f), 23), bias), 2);
    const __m256i bit = _mm256_sllv_epi32(one, _mm256_and_si256(k, _mm256_set1_epi32(7)));
    const __m256i m = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(mag + c));
    const __m256i keep = _mm256_andnot_si256(_mm256_cmpeq_epi32(major, zero), _mm256_cmpgt_epi32(m, weak));
    const __m256i v = _mm256_and_si256(bit, keep);
    const __m256i packed = _mm256_permute4x64_epi64(_mm256_packus_epi32(v, v), 0xD8);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + c), _mm256_castsi256_si128(packed));
  }
  for (; c < W - 1; ++c) {
    uint32_t votes = 0;
    for (int dc = -1; dc <= 1; ++dc)
      votes += (1u << (4 * a[c + dc])) + (1u << (4 * b[c + dc])) + (1u << (4 * d[c + dc]));
    out[c] = vote_pixel(votes, mag[c], weak_sq_floor);
  }
}

const bool g_have_avx2 = geometry::cpu_has_avx2();

}  // namespace

Quantized quantize_gradients(const cv::Mat& rgb, const Settings& s, bool training, cv::Mat* bits) {
  CV_Assert(rgb.type() == CV_8UC3);
  const int H = rgb.rows, W = rgb.cols;
  // Scratch images are kept per thread and image size between calls: fresh multi-megabyte
  // buffers for every frame cost more in page faults than the arithmetic (measured).
  struct Scratch {
    cv::Mat smoothed, sx, sy, planes_x[3], planes_y[3], mag, raw;
  };
  Scratch& S = sized_scratch<Scratch, Scratch>(H, W);  // the lambdas below use the caller's buffers
  cv::Mat &smoothed = S.smoothed, &sx = S.sx, &sy = S.sy;
  // OpenCV's cv::linemod: 7x7 Gaussian and 3x3 Sobel, both with replicated borders.
  cv::GaussianBlur(rgb, smoothed, cv::Size(7, 7), 0, 0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, sx, CV_16S, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, sy, CV_16S, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);

  // Strongest channel per pixel (storage is RGB, so B (index 2) wins ties first, then G) and
  // its unfiltered 8-bin orientation, zero on the outermost rows and columns as in OpenCV (the
  // zeros vote for bin 0 in the neighbours' majority vote). Branch-free so that it vectorises.
  const bool keep_xy = training || s.opencv_parity;
  cv::Mat gx, gy;
  cv::Mat& mag = S.mag;
  cv::Mat& raw = S.raw;
  mag.create(H, W, CV_32S);
  raw.create(H, W, CV_8U);
  raw.setTo(0);
  if (keep_xy) {
    gx.create(H, W, CV_16S);
    gy.create(H, W, CV_16S);
  }
  const int nt = s.num_threads;
  const bool exact = !s.opencv_parity;
  cv::Mat* planes_x = S.planes_x;
  cv::Mat* planes_y = S.planes_y;
  cv::split(sx, planes_x);
  cv::split(sy, planes_y);
  parallel_for(H, nt, 32, [&](int r) {
    thread_local std::vector<int16_t> bx, by;
    bx.resize(W);
    by.resize(W);
    select_row(planes_x[0].ptr<int16_t>(r), planes_x[1].ptr<int16_t>(r), planes_x[2].ptr<int16_t>(r),
               planes_y[0].ptr<int16_t>(r), planes_y[1].ptr<int16_t>(r), planes_y[2].ptr<int16_t>(r), W, bx.data(),
               by.data(), mag.ptr<int32_t>(r));
    if (keep_xy) {
      std::copy(bx.begin(), bx.end(), gx.ptr<int16_t>(r));
      std::copy(by.begin(), by.end(), gy.ptr<int16_t>(r));
    }
    if (exact && r > 0 && r < H - 1) {
      uint8_t* o = raw.ptr<uint8_t>(r);
      bin_row(bx.data() + 1, by.data() + 1, W - 2, o + 1);
    }
  });
  if (s.opencv_parity) {
    // cv::phase's approximate atan and OpenCV's rounding, so that bins agree bit for bit.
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
  }

  Quantized out;
  out.bits = label_image(H, W, bits, true);
  if (training) {
    out.strength = cv::Mat(H, W, CV_32F, cv::Scalar(0));
    out.angle = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  }
  if (H < 3 || W < 3) return out;
  const float weak_sq = s.weak_threshold * s.weak_threshold;
  const float strong_sq = s.strong_threshold * s.strong_threshold;
  // mag > weak_sq for integer mag <=> mag > floor(weak_sq)
  const int32_t weak_sq_floor = static_cast<int32_t>(std::floor(weak_sq));
  parallel_for(H - 2, nt, 32, [&](int i) {
    const int r = i + 1;
    thread_local std::vector<uint32_t> col;
    col.resize(static_cast<size_t>(W));
    const int32_t* m = mag.ptr<int32_t>(r);
    uint16_t* o = out.bits.ptr<uint16_t>(r);
    if (g_have_avx2)
      vote_row_avx2(raw.ptr<uint8_t>(r - 1), raw.ptr<uint8_t>(r), raw.ptr<uint8_t>(r + 1), m, W, weak_sq_floor, o);
    else
      vote_row(raw.ptr<uint8_t>(r - 1), raw.ptr<uint8_t>(r), raw.ptr<uint8_t>(r + 1), m, W, weak_sq_floor, col.data(),
               o);
    if (training) {
      const int16_t* x = gx.ptr<int16_t>(r);
      const int16_t* y = gy.ptr<int16_t>(r);
      float* st = out.strength.ptr<float>(r);
      float* an = out.angle.ptr<float>(r);
      for (int c = 1; c < W - 1; ++c) {
        if (o[c] && static_cast<float>(m[c]) > strong_sq) {  // angles only where features can be
          st[c] = static_cast<float>(m[c]);
          an[c] = std::atan2(static_cast<float>(y[c]), static_cast<float>(x[c]));
        }
      }
    }
  });
  return out;
}

}  // namespace posemotion::linemod
