// Over 400 lines on purpose: the depth pass, the back-face pass and the attribute pass share the
// per-face set-up and the scratch buffers of one render.
#include "render/renderer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "geometry/camera.hpp"
#include "geometry/parallel_for.hpp"
#include "geometry/rigid.hpp"
#include "render/raster.hpp"

namespace posemotion::render {
namespace {

// Pixel-centre bounds of a projected vertex, ceil and floor of u and v clamped to
// [-1, 16384] (the largest image side): a triangle covers no pixel centre when
// max(floor) < min(ceil) in u or v (ceil and floor are monotonic, so this is the test of
// the triangle's bounding box), decided with integers before any triangle set-up.
struct PixelBounds {
  int16_t cu, fu, cv, fv;
};

// floor(x) clamped to [-1, 16384], by truncation (std::floor is a slow sequence on x86-64
// without SSE4.1); x is finite.
int16_t floor_px(double x) {
  const double c = std::min(16384.0, std::max(-1.0, x));
  int i = static_cast<int>(c);
  if (static_cast<double>(i) > c) --i;
  return static_cast<int16_t>(i);
}
// ceil(x) clamped to [-1, 16384].
int16_t ceil_px(double x) {
  const double c = std::min(16384.0, std::max(-1.0, x));
  int i = static_cast<int>(c);
  if (static_cast<double>(i) < c) ++i;
  return static_cast<int16_t>(i);
}

// A face left for the second pass: its pixel box and the 1/z every pixel of the box must
// exceed for the face to be occluded (+inf: never dropped unseen, see occlusion_bound).
struct Deferred {
  int32_t face;
  int16_t x0, y0, x1, y1;
  double bound;
};

// Per-thread buffers of the full image size, kept cleared between renders (only the
// touched rectangle is reset), so a render never pays for clearing the whole frame.
struct Scratch {
  int width = 0, height = 0;
  std::vector<float> inv_depth;  // 0 = empty
  std::vector<int32_t> face;     // -1 = empty
  std::vector<float> cam;        // camera-frame positions, 3 per vertex
  std::vector<float> cam_normals;
  std::vector<ScreenVertex> screen;
  std::vector<PixelBounds> bounds;
  std::vector<uint8_t> front;      // camera-frame z >= znear
  std::vector<Deferred> deferred;  // faces seen from the back, drawn in the second pass

  void ensure(int w, int h) {
    if (w == width && h == height) return;
    width = w;
    height = h;
    inv_depth.assign(static_cast<size_t>(w) * static_cast<size_t>(h), 0.0f);
    face.assign(static_cast<size_t>(w) * static_cast<size_t>(h), -1);
  }
};

// Signed 2 x area of a projected triangle in the image (u right, v down); >= 0 when it is
// seen from its back (for z > 0 its sign is that of det[a b c] = ((b - a) x (c - a)) . a of
// the camera-frame vertices). Only orders the drawing (it never changes the image).
double image_area2(const ScreenVertex& A, const ScreenVertex& B, const ScreenVertex& C) {
  return (B.u - A.u) * (C.v - A.v) - (B.v - A.v) * (C.u - A.u);
}

// The triangle cannot take any pixel of its (small) pixel-centre box once every pixel there
// holds a 1/z above this bound: its nearest vertex's 1/z with a margin of 1e-5 (relative)
// for the rounding of the raster's 1/z plane. 1/z is affine over the triangle, so no point of
// it is nearer than its nearest vertex; the plane's rounding error is below 1e-11 relative
// unless the triangle is a sliver (|2 area| < 1e-3 L^2, L its bounding-box diagonal), which
// gets +inf (never dropped), as do large boxes (the raster is then cheaper than the test).
// Exact: a dropped triangle would not have changed any pixel. `area2`: its signed 2 x area.
double occlusion_bound(const ScreenVertex& A, const ScreenVertex& B, const ScreenVertex& C, double area2,
                       const Rect& box) {
  const int w = box.x1 - box.x0 + 1, h = box.y1 - box.y0 + 1;
  if (w * h > 24) return HUGE_VAL;
  const double du = std::max({A.u, B.u, C.u}) - std::min({A.u, B.u, C.u});
  const double dv = std::max({A.v, B.v, C.v}) - std::min({A.v, B.v, C.v});
  if (!(std::abs(area2) >= 1e-3 * (du * du + dv * dv))) return HUGE_VAL;
  return std::max({A.iz, B.iz, C.iz}) * (1.0 + 1e-5);
}

bool occluded(const Deferred& d, const Scratch& s) {
  if (!(d.bound < HUGE_VAL)) return false;
  for (int y = d.y0; y <= d.y1; ++y) {
    const float* zrow = s.inv_depth.data() + static_cast<size_t>(y) * static_cast<size_t>(s.width);
    for (int x = d.x0; x <= d.x1; ++x) {
      if (!(static_cast<double>(zrow[x]) > d.bound)) return false;
    }
  }
  return true;
}

// Attribute pass over the crop `box` (deferred shading: once per visible pixel).
void resolve(const Scratch& s, const Rect& box, const Intrinsics& K, const RenderOptions& opt,
             const std::vector<int32_t>& faces_, const std::vector<float>& normals_, const std::vector<float>& colors_,
             RenderResult& r) {
  r.x0 = box.x0;
  r.y0 = box.y0;
  r.width = box.x1 - box.x0 + 1;
  r.height = box.y1 - box.y0 + 1;
  const size_t npx = static_cast<size_t>(r.width) * static_cast<size_t>(r.height);
  r.depth.resize(npx);
  r.depth_mm.resize(npx);
  r.mask.resize(npx);
  // Depth and mask for every crop pixel, branch-free (the compiler vectorises it).
  for (int y = box.y0; y <= box.y1; ++y) {
    const size_t row = static_cast<size_t>(y) * static_cast<size_t>(opt.width) + static_cast<size_t>(box.x0);
    const int32_t* frow = s.face.data() + row;
    const float* zrow = s.inv_depth.data() + row;
    const size_t o = static_cast<size_t>(y - box.y0) * static_cast<size_t>(r.width);
    float* depth = r.depth.data() + o;
    uint16_t* depth_mm = r.depth_mm.data() + o;
    uint8_t* mask = r.mask.data() + o;
    for (int x = 0; x < r.width; ++x) {
      const bool hit = frow[x] >= 0;
      const float z = hit ? 1.0f / zrow[x] : 0.0f;
      const double mmd = static_cast<double>(z) * 1000.0 + 0.5;  // round half up (z > 0)
      depth[x] = z;
      depth_mm[x] = mmd < 65536.0 ? static_cast<uint16_t>(mmd) : uint16_t{0};
      mask[x] = hit ? uint8_t{255} : uint8_t{0};
    }
  }
  const bool want_normals = opt.normals || opt.color;
  if (!want_normals) return;
  if (opt.normals) r.normals.assign(3 * npx, 0.0f);
  if (opt.color) r.color.assign(3 * npx, 0);
  const bool has_n = !normals_.empty(), has_c = !colors_.empty();
  int32_t cached_face = -1;
  const int32_t* ids = nullptr;
  const float* p0 = nullptr;
  bool have_unit = false;
  Eigen::Vector3f face_n = Eigen::Vector3f::Zero(), face_a = face_n, face_q = face_n, face_unit = face_n;
  // Normalised ray x per crop column (per row as well with skew): one division per
  // column instead of one per pixel, the same value.
  // 1 / |d| of every crop pixel of the row, for the headlight (a loop the compiler vectorises).
  thread_local std::vector<float> ray_x, inv_ray_len;
  ray_x.resize(static_cast<size_t>(r.width));
  inv_ray_len.resize(static_cast<size_t>(r.width));
  for (int y = box.y0; y <= box.y1; ++y) {
    const size_t row = static_cast<size_t>(y) * static_cast<size_t>(opt.width);
    const double yn = (y - K.cy) / K.fy;
    if (y == box.y0 || K.skew != 0.0) {
      for (int x = box.x0; x <= box.x1; ++x) {
        ray_x[static_cast<size_t>(x - box.x0)] = static_cast<float>((x - K.cx - K.skew * yn) / K.fx);
      }
    }
    if (opt.color && opt.shade) {
      const float ynf = static_cast<float>(yn), yy1 = ynf * ynf + 1.0f;
      for (size_t i = 0; i < ray_x.size(); ++i) inv_ray_len[i] = 1.0f / std::sqrt(ray_x[i] * ray_x[i] + yy1);
    }
    for (int x = box.x0; x <= box.x1; ++x) {
      const int32_t f = s.face[row + static_cast<size_t>(x)];
      if (f < 0) continue;
      const size_t o = static_cast<size_t>(y - box.y0) * static_cast<size_t>(r.width) + static_cast<size_t>(x - box.x0);
      // Exact barycentrics of the pixel ray's hit on the original triangle
      // (Moeller-Trumbore with the ray d from the camera centre, rearranged so that
      // only three dot products with d remain per pixel: with e1 = p1 - p0,
      // e2 = p2 - p0, N = e1 x e2: det = -d.N, b1 = d.(e2 x -p0) / det,
      // b2 = d.(-p0 x e1) / det). Face terms are cached while the face repeats.
      if (f != cached_face) {
        cached_face = f;
        ids = &faces_[3 * static_cast<size_t>(f)];
        p0 = &s.cam[3 * static_cast<size_t>(ids[0])];
        const Eigen::Map<const Eigen::Vector3f> q0(p0);
        const Eigen::Map<const Eigen::Vector3f> q1(&s.cam[3 * static_cast<size_t>(ids[1])]);
        const Eigen::Map<const Eigen::Vector3f> q2(&s.cam[3 * static_cast<size_t>(ids[2])]);
        const Eigen::Vector3f e1 = q1 - q0, e2 = q2 - q0, minus_p0 = -q0;
        face_n = e1.cross(e2);
        face_a = e2.cross(minus_p0);
        face_q = minus_p0.cross(e1);
        have_unit = false;  // the face normal is only needed without vertex normals
      }
      const Eigen::Vector3f d(ray_x[static_cast<size_t>(x - box.x0)], static_cast<float>(yn), 1.0f);
      float b1 = 1.0f / 3.0f, b2 = 1.0f / 3.0f;
      const float det = -d.dot(face_n);
      if (std::abs(det) > 1e-20f) {
        const float inv_det = 1.0f / det;
        b1 = std::clamp(d.dot(face_a) * inv_det, 0.0f, 1.0f);
        b2 = std::clamp(d.dot(face_q) * inv_det, 0.0f, 1.0f);
        if (b1 + b2 > 1.0f) {
          const float sum = b1 + b2;
          b1 /= sum;
          b2 /= sum;
        }
      }
      const float b0 = 1.0f - b1 - b2;
      Eigen::Vector3f n;
      bool have_n = false;
      if (has_n) {
        const Eigen::Map<const Eigen::Vector3f> n0(&s.cam_normals[3 * static_cast<size_t>(ids[0])]);
        const Eigen::Map<const Eigen::Vector3f> n1(&s.cam_normals[3 * static_cast<size_t>(ids[1])]);
        const Eigen::Map<const Eigen::Vector3f> n2(&s.cam_normals[3 * static_cast<size_t>(ids[2])]);
        n = b0 * n0 + b1 * n1 + b2 * n2;
        const float len = n.norm();
        have_n = len > 1e-6f;
        if (have_n) n *= 1.0f / len;
      }
      if (!have_n) {
        if (!have_unit) {
          have_unit = true;
          const float len = face_n.norm();
          face_unit = len > 0.0f ? Eigen::Vector3f(face_n / len) : Eigen::Vector3f(0, 0, -1);
          if (face_unit.dot(Eigen::Map<const Eigen::Vector3f>(p0)) > 0.0f)
            face_unit = -face_unit;  // towards the camera
        }
        n = face_unit;
      }
      if (opt.normals) {
        r.normals[3 * o] = n.x();
        r.normals[3 * o + 1] = n.y();
        r.normals[3 * o + 2] = n.z();
      }
      if (opt.color) {
        const float shade =
            opt.shade ? kAmbient + (1.0f - kAmbient) * std::abs(n.dot(d)) * inv_ray_len[static_cast<size_t>(x - box.x0)]
                      : 1.0f;
        const float* c0 = has_c ? &colors_[3 * static_cast<size_t>(ids[0])] : nullptr;
        const float* c1 = has_c ? &colors_[3 * static_cast<size_t>(ids[1])] : nullptr;
        const float* c2 = has_c ? &colors_[3 * static_cast<size_t>(ids[2])] : nullptr;
        for (int k = 0; k < 3; ++k) {
          const float base = has_c ? b0 * c0[k] + b1 * c1[k] + b2 * c2[k] : static_cast<float>(kDefaultGrey);
          r.color[3 * o + static_cast<size_t>(k)] = static_cast<uint8_t>(std::min(255.0f, base * shade + 0.5f));
        }
      }
    }
  }
}

}  // namespace

void validate_options(const RenderOptions& o) {
  if (o.width <= 0 || o.height <= 0 || o.width > 16384 || o.height > 16384) {
    std::ostringstream msg;
    msg << "size: width and height must be in [1, 16384], got (" << o.width << ", " << o.height << ")";
    throw std::invalid_argument(msg.str());
  }
  if (!(std::isfinite(o.znear) && o.znear > 0.0)) {
    throw std::invalid_argument("znear: must be a finite positive distance in metres");
  }
}

void validate_intrinsics(const Intrinsics& K) {
  Eigen::Matrix3d M;
  M << K.fx, K.skew, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0;
  geometry::validate_intrinsics(M, "K");
}

int64_t RenderResult::pixel_count() const { return std::count(mask.begin(), mask.end(), uint8_t{255}); }

Renderer::Renderer(const io::Mesh& mesh) {
  io::Mesh checked = mesh;
  io::validate_mesh(checked);
  const auto n = static_cast<size_t>(checked.vertices.rows());
  positions_.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k)
      positions_[3 * i + k] = static_cast<float>(checked.vertices(static_cast<Eigen::Index>(i), k));
  }
  if (checked.has_normals()) {
    normals_.resize(3 * n);
    for (size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k)
        normals_[3 * i + k] = static_cast<float>(checked.normals(static_cast<Eigen::Index>(i), k));
    }
  }
  if (checked.has_colors()) colors_f_.assign(checked.colors.data(), checked.colors.data() + 3 * n);
  faces_.assign(checked.faces.data(), checked.faces.data() + checked.faces.size());
  closed_outward_ = io::is_closed_oriented(checked) && io::signed_volume(checked) > 0.0;
}

RenderResult Renderer::render(const Eigen::Matrix4d& T_cam_obj_in, const Intrinsics& K,
                              const RenderOptions& opt) const {
  validate_options(opt);
  validate_intrinsics(K);
  const Eigen::Matrix4d T = geometry::validate_rigid(T_cam_obj_in, "T_cam_obj");
  thread_local Scratch s;
  s.ensure(opt.width, opt.height);
  const size_t nv = positions_.size() / 3;
  s.cam.resize(3 * nv);
  s.screen.resize(nv);
  const double znear = opt.znear;
  auto project = [&](double x, double y, double z) {
    const double iz = 1.0 / z;
    return ScreenVertex{K.fx * x * iz + K.skew * y * iz + K.cx, K.fy * y * iz + K.cy, iz};
  };
  s.bounds.resize(nv);
  s.front.resize(nv);
  for (size_t i = 0; i < nv; ++i) {
    const double x = positions_[3 * i], y = positions_[3 * i + 1], z = positions_[3 * i + 2];
    const double cx = T(0, 0) * x + T(0, 1) * y + T(0, 2) * z + T(0, 3);
    const double cy = T(1, 0) * x + T(1, 1) * y + T(1, 2) * z + T(1, 3);
    const double cz = T(2, 0) * x + T(2, 1) * y + T(2, 2) * z + T(2, 3);
    s.cam[3 * i] = static_cast<float>(cx);
    s.cam[3 * i + 1] = static_cast<float>(cy);
    s.cam[3 * i + 2] = static_cast<float>(cz);
    // In front by the stored (float) z, the one the face loop and clipping use.
    s.front[i] = s.cam[3 * i + 2] >= znear;
    if (s.front[i]) {
      const ScreenVertex sv = project(cx, cy, cz);
      s.screen[i] = sv;
      s.bounds[i] = PixelBounds{ceil_px(sv.u), floor_px(sv.u), ceil_px(sv.v), floor_px(sv.v)};
    }
  }
  const bool want_normals = opt.normals || opt.color;
  if (want_normals && !normals_.empty()) {
    s.cam_normals.resize(3 * nv);
    for (size_t i = 0; i < nv; ++i) {
      const double x = normals_[3 * i], y = normals_[3 * i + 1], z = normals_[3 * i + 2];
      for (int k = 0; k < 3; ++k)
        s.cam_normals[3 * i + k] = static_cast<float>(T(k, 0) * x + T(k, 1) * y + T(k, 2) * z);
    }
  }

  const RasterFn raster = active_raster();
  const RasterTarget target{opt.width, opt.height, s.inv_depth.data(), s.face.data()};
  Rect touched;
  const bool cull = opt.cull_back || (opt.auto_cull && closed_outward_);
  const int last_x = opt.width - 1, last_y = opt.height - 1;
  auto back_facing = [](const float* p0, const float* p1, const float* p2) {
    const Eigen::Vector3f a(p0[0], p0[1], p0[2]), b(p1[0], p1[1], p1[2]), c(p2[0], p2[1], p2[2]);
    return (b - a).cross(c - a).dot(a) >= 0.0f;  // the normal points away from the camera
  };
  // Two passes: faces turned towards the camera first, the others after them, when the depth
  // buffer is mostly filled, so that most can be dropped by `occluded` without set-up. The
  // raster's tie rule makes the buffers independent of this order (raster.hpp).
  s.deferred.clear();
  const size_t nf = faces_.size() / 3;
  for (size_t f = 0; f < nf; ++f) {
    const auto i0 = static_cast<size_t>(faces_[3 * f]), i1 = static_cast<size_t>(faces_[3 * f + 1]),
               i2 = static_cast<size_t>(faces_[3 * f + 2]);
    const int n_front = s.front[i0] + s.front[i1] + s.front[i2];
    if (n_front == 0) continue;
    const auto fid = static_cast<int32_t>(f);
    if (n_front == 3) {
      // Most faces of a detailed mesh cover no pixel centre: reject them with integers.
      const PixelBounds &b0 = s.bounds[i0], &b1 = s.bounds[i1], &b2 = s.bounds[i2];
      const int x0 = std::max<int>(0, std::min({b0.cu, b1.cu, b2.cu}));
      const int x1 = std::min<int>(last_x, std::max({b0.fu, b1.fu, b2.fu}));
      if (x1 < x0) continue;
      const int y0 = std::max<int>(0, std::min({b0.cv, b1.cv, b2.cv}));
      const int y1 = std::min<int>(last_y, std::max({b0.fv, b1.fv, b2.fv}));
      if (y1 < y0) continue;
      if (cull && back_facing(&s.cam[3 * i0], &s.cam[3 * i1], &s.cam[3 * i2])) continue;
      // The same box as the raster's own double computation (ceil and floor are monotonic).
      Rect box;
      box.x0 = x0;
      box.y0 = y0;
      box.x1 = x1;
      box.y1 = y1;
      if (!cull) {
        const double area2 = image_area2(s.screen[i0], s.screen[i1], s.screen[i2]);
        if (area2 >= 0.0) {  // seen from the back: second pass
          s.deferred.push_back(Deferred{fid, static_cast<int16_t>(x0), static_cast<int16_t>(y0),
                                        static_cast<int16_t>(x1), static_cast<int16_t>(y1),
                                        occlusion_bound(s.screen[i0], s.screen[i1], s.screen[i2], area2, box)});
          continue;
        }
      }
      raster(s.screen[i0], s.screen[i1], s.screen[i2], fid, target, touched, &box);
      continue;
    }
    const size_t idx[3] = {i0, i1, i2};
    const float* p[3] = {&s.cam[3 * i0], &s.cam[3 * i1], &s.cam[3 * i2]};
    if (cull && back_facing(p[0], p[1], p[2])) continue;
    const bool in_front[3] = {s.front[i0] != 0, s.front[i1] != 0, s.front[i2] != 0};
    // Near-plane clipping (Sutherland-Hodgman against z = znear). The crossing point of
    // an edge is computed from its lower-index endpoint so that neighbours sharing the
    // edge get the bit-identical point.
    ScreenVertex poly[4];
    int np = 0;
    for (int k = 0; k < 3; ++k) {
      const int k2 = (k + 1) % 3;
      if (in_front[k]) poly[np++] = s.screen[idx[k]];
      if (in_front[k] != in_front[k2]) {
        const int lo = idx[k] < idx[k2] ? k : k2, hi = lo == k ? k2 : k;
        const double za = p[lo][2], zb = p[hi][2];
        const double t = (znear - za) / (zb - za);
        const double x = p[lo][0] + t * (p[hi][0] - p[lo][0]);
        const double y = p[lo][1] + t * (p[hi][1] - p[lo][1]);
        poly[np++] = project(x, y, znear);
      }
    }
    for (int k = 1; k + 1 < np; ++k) raster(poly[0], poly[k], poly[k + 1], fid, target, touched, nullptr);
  }
  for (const Deferred& d : s.deferred) {
    if (occluded(d, s)) continue;
    const auto f = static_cast<size_t>(d.face);
    const auto i0 = static_cast<size_t>(faces_[3 * f]), i1 = static_cast<size_t>(faces_[3 * f + 1]),
               i2 = static_cast<size_t>(faces_[3 * f + 2]);
    Rect box;
    box.x0 = d.x0;
    box.y0 = d.y0;
    box.x1 = d.x1;
    box.y1 = d.y1;
    raster(s.screen[i0], s.screen[i1], s.screen[i2], d.face, target, touched, &box);
  }

  RenderResult r;
  r.image_width = opt.width;
  r.image_height = opt.height;
  if (touched.empty()) return r;
  // Tight bounding box of the covered pixels: per row, the first and the last one.
  Rect box;
  for (int y = touched.y0; y <= touched.y1; ++y) {
    const int32_t* frow = s.face.data() + static_cast<size_t>(y) * static_cast<size_t>(opt.width);
    int first = touched.x0;
    while (first <= touched.x1 && frow[first] < 0) ++first;
    if (first > touched.x1) continue;
    int last = touched.x1;
    while (frow[last] < 0) --last;
    box.add(first, y, last, y);
  }
  if (!box.empty()) resolve(s, box, K, opt, faces_, normals_, colors_f_, r);
  // Reset the touched rectangle so the next render starts from an empty buffer.
  for (int y = touched.y0; y <= touched.y1; ++y) {
    const size_t row = static_cast<size_t>(y) * static_cast<size_t>(opt.width);
    std::fill(s.inv_depth.begin() + static_cast<std::ptrdiff_t>(row + touched.x0),
              s.inv_depth.begin() + static_cast<std::ptrdiff_t>(row + touched.x1 + 1), 0.0f);
    std::fill(s.face.begin() + static_cast<std::ptrdiff_t>(row + touched.x0),
              s.face.begin() + static_cast<std::ptrdiff_t>(row + touched.x1 + 1), -1);
  }
  return r;
}

std::vector<RenderResult> Renderer::render_many(const std::vector<Eigen::Matrix4d>& poses, const Intrinsics& K,
                                                const RenderOptions& opt, int threads) const {
  validate_options(opt);
  validate_intrinsics(K);
  // Validate every pose up front so a bad one fails before any work (and off-thread
  // exceptions never need to cross threads).
  std::vector<Eigen::Matrix4d> checked(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    checked[i] = geometry::validate_rigid(poses[i], "T_cam_obj[" + std::to_string(i) + "]");
  }
  std::vector<RenderResult> results(poses.size());
  geometry::parallel_for_index(checked.size(), geometry::resolve_thread_count(threads, poses.size()),
                               [&](size_t i) { results[i] = render(checked[i], K, opt); });
  return results;
}

}  // namespace posemotion::render
