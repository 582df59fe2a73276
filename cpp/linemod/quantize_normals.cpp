// Surface-normal modality (report section 3.3.2; Hinterstoisser et al. TPAMI 2012, sec. 2.6).
// Unlike OpenCV (focal length hard-coded to 1150) the normal is computed from the back-projected
// neighbours with the intrinsics of the image.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include <algorithm>
#include <immintrin.h>
#include <vector>

#include "geometry/cpu_features.hpp"
#include "linemod/quantize.hpp"

namespace posemotion::linemod {
namespace {

// Row kernels built for AVX2 and the baseline with run-time selection (GCC multi-versioning).
#define PM_CLONES __attribute__((target_clones("avx2", "default")))

// Back-projected coordinates of every pixel of a row, in the same operations (and so the same
// roundings) as the per-pixel formula below: X = float((u - cx) * z / fx), Y = float((v - cy) * z / fy).
// A pixel's four neighbours share them, so the division count drops from 8 to 2 per pixel.
PM_CLONES void backproject_row(const uint16_t* __restrict z, const double* __restrict u_minus_cx, double v_minus_cy,
                               double fx, double fy, int W, float* __restrict X, float* __restrict Y) {
  for (int u = 0; u < W; ++u) {
    const double zd = static_cast<double>(z[u]);
    X[u] = static_cast<float>(u_minus_cx[u] * zd / fx);
    Y[u] = static_cast<float>(v_minus_cy * zd / fy);
  }
}

// Label bit of one pixel from its depths and the back-projections of its four neighbours
// (X, Y of the left/right/up/down neighbour), 0 when unlabelled. Same operations, in the same
// order, as the per-pixel reference below.
inline uint16_t label_pixel(int z, int zl, int zr, int zu, int zd, float xl, float xr, float yl, float yr, float xu,
                            float xd, float yu, float yd, int jump, int far, float cos_frontal) {
  if (z == 0 || z > far || zl == 0 || zr == 0 || zu == 0 || zd == 0) return 0;
  if (std::abs(zl - z) > jump || std::abs(zr - z) > jump || std::abs(zu - z) > jump || std::abs(zd - z) > jump)
    return 0;
  const float ax = xr - xl, ay = yr - yl, az = static_cast<float>(zr - zl);
  const float bx = xd - xu, by = yd - yu, bz = static_cast<float>(zd - zu);
  float nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
  const float norm = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (!(norm > 0.0f)) return 0;
  if (nz > 0.0f) {
    nx = -nx;
    ny = -ny;
    nz = -nz;
  }
  if (-nz / norm >= cos_frontal) return 1u << 8;
  const float tan_22_5 = 0.41421356f;
  const float ax_ = std::fabs(nx), ay_ = std::fabs(ny);
  int label;
  if (ay_ <= tan_22_5 * ax_) label = nx >= 0 ? 0 : 4;
  else if (ax_ <= tan_22_5 * ay_) label = ny >= 0 ? 2 : 6;
  else if (nx >= 0) label = ny >= 0 ? 1 : 7;
  else label = ny >= 0 ? 3 : 5;
  return static_cast<uint16_t>(1u << label);
}

struct LabelRowArgs {
  const uint16_t *up, *row, *dn;             // depth rows v - step, v, v + step
  const float *Xu, *Yu, *Xr, *Yr, *Xd, *Yd;  // their back-projections
  int W, step, jump, far;
  float cos_frontal;
  uint16_t* out;
};

void label_row_scalar(const LabelRowArgs& a, int u0) {
  const int st = a.step;
  for (int u = std::max(u0, st); u < a.W - st; ++u)
    a.out[u] =
        label_pixel(a.row[u], a.row[u - st], a.row[u + st], a.up[u], a.dn[u], a.Xr[u - st], a.Xr[u + st], a.Yr[u - st],
                    a.Yr[u + st], a.Xu[u], a.Xd[u], a.Yu[u], a.Yd[u], a.jump, a.far, a.cos_frontal);
}

__attribute__((target("avx2"))) inline __m256i load_z8(const uint16_t* p) {
  return _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}
__attribute__((target("avx2"))) inline __m256i bits(int b) { return _mm256_set1_epi32(1 << b); }
// m ? if_true : if_false per lane (m: all-ones or all-zeros float compare result)
__attribute__((target("avx2"))) inline __m256i sel(__m256 m, __m256i if_true, __m256i if_false) {
  return _mm256_blendv_epi8(if_false, if_true, _mm256_castps_si256(m));
}

// 8 pixels per step with AVX2, branch-free (masks instead of the early returns); IEEE
// operations identical to label_pixel (no FMA: the target is plain AVX2), so identical labels.
__attribute__((target("avx2"))) void label_row_avx2(const LabelRowArgs& a) {
  const int st = a.step;
  const __m256i zero = _mm256_setzero_si256(), far = _mm256_set1_epi32(a.far), jump = _mm256_set1_epi32(a.jump);
  const __m256 sign = _mm256_set1_ps(-0.0f), fzero = _mm256_setzero_ps();
  const __m256 tan_22_5 = _mm256_set1_ps(0.41421356f), cos_frontal = _mm256_set1_ps(a.cos_frontal);
  int u = st;
  for (; u + 8 <= a.W - st; u += 8) {
    const __m256i z = load_z8(a.row + u), zl = load_z8(a.row + u - st), zr = load_z8(a.row + u + st);
    const __m256i zu = load_z8(a.up + u), zd = load_z8(a.dn + u);
    __m256i bad = _mm256_or_si256(_mm256_cmpeq_epi32(z, zero), _mm256_cmpgt_epi32(z, far));
    bad = _mm256_or_si256(bad, _mm256_or_si256(_mm256_cmpeq_epi32(zl, zero), _mm256_cmpeq_epi32(zr, zero)));
    bad = _mm256_or_si256(bad, _mm256_or_si256(_mm256_cmpeq_epi32(zu, zero), _mm256_cmpeq_epi32(zd, zero)));
    bad = _mm256_or_si256(bad, _mm256_cmpgt_epi32(_mm256_abs_epi32(_mm256_sub_epi32(zl, z)), jump));
    bad = _mm256_or_si256(bad, _mm256_cmpgt_epi32(_mm256_abs_epi32(_mm256_sub_epi32(zr, z)), jump));
    bad = _mm256_or_si256(bad, _mm256_cmpgt_epi32(_mm256_abs_epi32(_mm256_sub_epi32(zu, z)), jump));
    bad = _mm256_or_si256(bad, _mm256_cmpgt_epi32(_mm256_abs_epi32(_mm256_sub_epi32(zd, z)), jump));
    const __m256 ax = _mm256_sub_ps(_mm256_loadu_ps(a.Xr + u + st), _mm256_loadu_ps(a.Xr + u - st));
    const __m256 ay = _mm256_sub_ps(_mm256_loadu_ps(a.Yr + u + st), _mm256_loadu_ps(a.Yr + u - st));
    const __m256 az = _mm256_cvtepi32_ps(_mm256_sub_epi32(zr, zl));
    const __m256 bx = _mm256_sub_ps(_mm256_loadu_ps(a.Xd + u), _mm256_loadu_ps(a.Xu + u));
    const __m256 by = _mm256_sub_ps(_mm256_loadu_ps(a.Yd + u), _mm256_loadu_ps(a.Yu + u));
    const __m256 bz = _mm256_cvtepi32_ps(_mm256_sub_epi32(zd, zu));
    __m256 nx = _mm256_sub_ps(_mm256_mul_ps(ay, bz), _mm256_mul_ps(az, by));
    __m256 ny = _mm256_sub_ps(_mm256_mul_ps(az, bx), _mm256_mul_ps(ax, bz));
    __m256 nz = _mm256_sub_ps(_mm256_mul_ps(ax, by), _mm256_mul_ps(ay, bx));
    const __m256 norm = _mm256_sqrt_ps(
        _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(nx, nx), _mm256_mul_ps(ny, ny)), _mm256_mul_ps(nz, nz)));
    const __m256 flip = _mm256_and_ps(_mm256_cmp_ps(nz, fzero, _CMP_GT_OQ), sign);  // sign bit where nz > 0
    nx = _mm256_xor_ps(nx, flip);
    ny = _mm256_xor_ps(ny, flip);
    nz = _mm256_xor_ps(nz, flip);
    const __m256 frontal = _mm256_cmp_ps(_mm256_div_ps(_mm256_xor_ps(nz, sign), norm), cos_frontal, _CMP_GE_OQ);
    const __m256 anx = _mm256_andnot_ps(sign, nx), any = _mm256_andnot_ps(sign, ny);
    const __m256 horizontal = _mm256_cmp_ps(any, _mm256_mul_ps(tan_22_5, anx), _CMP_LE_OQ);
    const __m256 vertical = _mm256_cmp_ps(anx, _mm256_mul_ps(tan_22_5, any), _CMP_LE_OQ);
    const __m256 px = _mm256_cmp_ps(nx, fzero, _CMP_GE_OQ), py = _mm256_cmp_ps(ny, fzero, _CMP_GE_OQ);
    const __m256i diagonal = sel(px, sel(py, bits(1), bits(7)), sel(py, bits(3), bits(5)));
    const __m256i tilted =
        sel(horizontal, sel(px, bits(0), bits(4)), sel(vertical, sel(py, bits(2), bits(6)), diagonal));
    __m256i label = sel(frontal, bits(8), tilted);
    const __m256 has_norm = _mm256_cmp_ps(norm, fzero, _CMP_GT_OQ);
    label = _mm256_and_si256(_mm256_andnot_si256(bad, label), _mm256_castps_si256(has_norm));
    const __m256i packed = _mm256_permute4x64_epi64(_mm256_packus_epi32(label, label), 0xD8);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(a.out + u), _mm256_castsi256_si128(packed));
  }
  label_row_scalar(a, u);
}

using LabelRowFn = void (*)(const LabelRowArgs&);
LabelRowFn pick_label_row() {
  if (geometry::cpu_has_avx2()) return label_row_avx2;
  return [](const LabelRowArgs& a) { label_row_scalar(a, a.step); };
}
const LabelRowFn g_label_row = pick_label_row();

// Per-pixel reference (also the training path, which needs strength and angle).
Quantized normals_reference(const cv::Mat& depth, double fx, double fy, double cx, double cy, const Settings& s,
                            bool training) {
  CV_Assert(depth.type() == CV_16U);
  const int H = depth.rows, W = depth.cols;
  constexpr int step = 2;  // neighbours at +-2 pixels: a 5x5 footprint like OpenCV's
  const float tan_22_5 = 0.41421356f;
  const float cos_frontal = std::cos(20.0f * static_cast<float>(M_PI) / 180.0f);
  Quantized out;
  out.bits = cv::Mat(H, W, CV_16U, cv::Scalar(0));
  if (training) {
    out.strength = cv::Mat(H, W, CV_32F, cv::Scalar(0));
    out.angle = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  }
  const int jump = s.depth_jump_mm, far = s.max_depth_mm;
  for (int v = step; v < H - step; ++v) {
    const uint16_t* row = depth.ptr<uint16_t>(v);
    const uint16_t* up = depth.ptr<uint16_t>(v - step);
    const uint16_t* dn = depth.ptr<uint16_t>(v + step);
    uint16_t* o = out.bits.ptr<uint16_t>(v);
    for (int u = step; u < W - step; ++u) {
      const int z = row[u];
      if (z == 0 || z > far) continue;
      const int zl = row[u - step], zr = row[u + step], zu = up[u], zd = dn[u];
      if (zl == 0 || zr == 0 || zu == 0 || zd == 0) continue;
      if (std::abs(zl - z) > jump || std::abs(zr - z) > jump || std::abs(zu - z) > jump || std::abs(zd - z) > jump)
        continue;
      // Back-projected tangent vectors P(u+2)-P(u-2), P(v+2)-P(v-2) (mm), normal = their cross.
      const float xl = static_cast<float>((u - step - cx) * zl / fx);
      const float xr = static_cast<float>((u + step - cx) * zr / fx);
      const float yl = static_cast<float>((v - cy) * zl / fy), yr = static_cast<float>((v - cy) * zr / fy);
      const float xu = static_cast<float>((u - cx) * zu / fx), xd = static_cast<float>((u - cx) * zd / fx);
      const float yu = static_cast<float>((v - step - cy) * zu / fy);
      const float yd = static_cast<float>((v + step - cy) * zd / fy);
      const float ax = xr - xl, ay = yr - yl, az = static_cast<float>(zr - zl);
      const float bx = xd - xu, by = yd - yu, bz = static_cast<float>(zd - zu);
      float nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
      const float norm = std::sqrt(nx * nx + ny * ny + nz * nz);
      if (!(norm > 0.0f)) continue;
      if (nz > 0.0f) {
        nx = -nx;
        ny = -ny;
        nz = -nz;
      }  // orient towards the camera
      const float cos_tilt = -nz / norm;
      int label;
      if (cos_tilt >= cos_frontal) {
        label = 8;
      } else {
        const float ax_ = std::fabs(nx), ay_ = std::fabs(ny);
        if (ay_ <= tan_22_5 * ax_) label = nx >= 0 ? 0 : 4;
        else if (ax_ <= tan_22_5 * ay_) label = ny >= 0 ? 2 : 6;
        else if (nx >= 0) label = ny >= 0 ? 1 : 7;
        else label = ny >= 0 ? 3 : 5;
      }
      o[u] = static_cast<uint16_t>(1u << label);
      if (training) {
        // Prefer tilted normals (more distinctive); frontal ones still qualify.
        out.strength.ptr<float>(v)[u] = 1.0f + (1.0f - cos_tilt);
        out.angle.ptr<float>(v)[u] = std::atan2(ny, nx);
      }
    }
  }
  return out;
}

}  // namespace

Quantized quantize_normals(const cv::Mat& depth, double fx, double fy, double cx, double cy, const Settings& s,
                           bool training, cv::Mat* bits) {
  CV_Assert(depth.type() == CV_16U);
  if (training) return normals_reference(depth, fx, fy, cx, cy, s, true);
  const int H = depth.rows, W = depth.cols;
  constexpr int step = 2;
  Quantized out;
  out.bits = label_image(H, W, bits, true);
  if (H <= 2 * step || W <= 2 * step) return out;
  const float cos_frontal = std::cos(20.0f * static_cast<float>(M_PI) / 180.0f);
  thread_local std::vector<double> u_minus_cx;
  thread_local std::vector<float> X, Y;  // back-projections of every pixel, row-major
  u_minus_cx.resize(static_cast<size_t>(W));
  X.resize(static_cast<size_t>(W) * H);
  Y.resize(static_cast<size_t>(W) * H);
  for (int u = 0; u < W; ++u) u_minus_cx[u] = u - cx;
  for (int v = 0; v < H; ++v)
    backproject_row(depth.ptr<uint16_t>(v), u_minus_cx.data(), v - cy, fx, fy, W, X.data() + static_cast<size_t>(v) * W,
                    Y.data() + static_cast<size_t>(v) * W);
  for (int v = step; v < H - step; ++v) {
    const size_t ru = static_cast<size_t>(v - step) * W, rr = static_cast<size_t>(v) * W,
                 rd = static_cast<size_t>(v + step) * W;
    g_label_row(LabelRowArgs{depth.ptr<uint16_t>(v - step), depth.ptr<uint16_t>(v), depth.ptr<uint16_t>(v + step),
                             X.data() + ru, Y.data() + ru, X.data() + rr, Y.data() + rr, X.data() + rd, Y.data() + rd,
                             W, step, s.depth_jump_mm, s.max_depth_mm, cos_frontal, out.bits.ptr<uint16_t>(v)});
  }
  return out;
}

}  // namespace posemotion::linemod
