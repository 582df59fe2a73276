// Surface-normal modality (report section 3.3.2; Hinterstoisser et al. TPAMI 2012, sec. 2.6).
// Unlike OpenCV (focal length hard-coded to 1150) the normal is computed from the back-projected
// neighbours with the intrinsics of the image.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include <vector>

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

// Labels of row v (columns step .. W-step-1) from the depth rows v-step, v, v+step and their
// back-projections; branch-free so that it vectorises. Identical decisions to the reference
// (normals_reference) pixel for pixel.
PM_CLONES void label_row(const uint16_t* __restrict up, const uint16_t* __restrict row, const uint16_t* __restrict dn,
                         const float* __restrict Xu, const float* __restrict Yu, const float* __restrict Xr,
                         const float* __restrict Yr, const float* __restrict Xd, const float* __restrict Yd, int W,
                         int step, int jump, int far, float cos_frontal, uint16_t* __restrict out) {
  const float tan_22_5 = 0.41421356f;
  for (int u = step; u < W - step; ++u) {
    const int z = row[u], zl = row[u - step], zr = row[u + step], zu = up[u], zd = dn[u];
    const int dl = zl - z, dr = zr - z, du = zu - z, dd = zd - z;
    const bool depth_ok = (z != 0) & (z <= far) & (zl != 0) & (zr != 0) & (zu != 0) & (zd != 0) &
                          (dl <= jump) & (-dl <= jump) & (dr <= jump) & (-dr <= jump) & (du <= jump) &
                          (-du <= jump) & (dd <= jump) & (-dd <= jump);
    const float ax = Xr[u + step] - Xr[u - step], ay = Yr[u + step] - Yr[u - step];
    const float az = static_cast<float>(zr - zl);
    const float bx = Xd[u] - Xu[u], by = Yd[u] - Yu[u], bz = static_cast<float>(zd - zu);
    float nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
    const float norm = std::sqrt(nx * nx + ny * ny + nz * nz);
    const bool flip = nz > 0.0f;  // orient towards the camera
    nx = flip ? -nx : nx;
    ny = flip ? -ny : ny;
    nz = flip ? -nz : nz;
    const float cos_tilt = -nz / norm;
    const float ax_ = std::fabs(nx), ay_ = std::fabs(ny);
    const bool horizontal = ay_ <= tan_22_5 * ax_, vertical = ax_ <= tan_22_5 * ay_;
    const bool px = nx >= 0.0f, py = ny >= 0.0f;
    // label bits: 0 +x, 1 +x+y, 2 +y, 3 -x+y, 4 -x, 5 -x-y, 6 -y, 7 +x-y, 8 frontal
    const int diagonal = px ? (py ? 1 << 1 : 1 << 7) : (py ? 1 << 3 : 1 << 5);
    const int tilted = horizontal ? (px ? 1 << 0 : 1 << 4) : (vertical ? (py ? 1 << 2 : 1 << 6) : diagonal);
    const int bit = cos_tilt >= cos_frontal ? 1 << 8 : tilted;
    out[u] = static_cast<uint16_t>(depth_ok & (norm > 0.0f) ? bit : 0);
  }
}

// Per-pixel reference (also the training path, which needs strength and angle).
Quantized normals_reference(const cv::Mat& depth, double fx, double fy, double cx, double cy,
                            const Settings& s, bool training) {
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
      if (std::abs(zl - z) > jump || std::abs(zr - z) > jump || std::abs(zu - z) > jump ||
          std::abs(zd - z) > jump)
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
      if (nz > 0.0f) { nx = -nx; ny = -ny; nz = -nz; }  // orient towards the camera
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

Quantized quantize_normals(const cv::Mat& depth, double fx, double fy, double cx, double cy,
                           const Settings& s, bool training) {
  CV_Assert(depth.type() == CV_16U);
  if (training) return normals_reference(depth, fx, fy, cx, cy, s, true);
  const int H = depth.rows, W = depth.cols;
  constexpr int step = 2;
  Quantized out;
  out.bits = cv::Mat(H, W, CV_16U, cv::Scalar(0));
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
    label_row(depth.ptr<uint16_t>(v - step), depth.ptr<uint16_t>(v), depth.ptr<uint16_t>(v + step), X.data() + ru,
              Y.data() + ru, X.data() + rr, Y.data() + rr, X.data() + rd, Y.data() + rd, W, step, s.depth_jump_mm,
              s.max_depth_mm, cos_frontal, out.bits.ptr<uint16_t>(v));
  }
  return out;
}

}  // namespace posemotion::linemod
