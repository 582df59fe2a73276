// Surface-normal modality (report section 3.3.2; Hinterstoisser et al. TPAMI 2012, sec. 2.6).
// Unlike OpenCV (focal length hard-coded to 1150) the normal is computed from the back-projected
// neighbours with the intrinsics of the image.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "linemod/quantize.hpp"

namespace posemotion::linemod {

Quantized quantize_normals(const cv::Mat& depth, double fx, double fy, double cx, double cy,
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

}  // namespace posemotion::linemod
