#include "render/renderer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "geometry/rigid.hpp"

namespace posemotion::render {
namespace {

struct ScreenVertex {
  double u, v, iz;  // pixel coordinates and 1/z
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

  void ensure(int w, int h) {
    if (w == width && h == height) return;
    width = w;
    height = h;
    inv_depth.assign(static_cast<size_t>(w) * static_cast<size_t>(h), 0.0f);
    face.assign(static_cast<size_t>(w) * static_cast<size_t>(h), -1);
  }
};

struct Rect {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;  // inclusive
  bool empty() const { return x1 < x0 || y1 < y0; }
  void add(int ax0, int ay0, int ax1, int ay1) {
    x0 = std::min(x0, ax0); y0 = std::min(y0, ay0);
    x1 = std::max(x1, ax1); y1 = std::max(y1, ay1);
  }
};

bool lex_less(const ScreenVertex& a, const ScreenVertex& b) {
  return a.u < b.u || (a.u == b.u && a.v < b.v);
}

// One edge of a triangle in canonical orientation (a lexicographically before b), so
// that the two triangles sharing it evaluate bit-identical edge values.
struct Edge {
  double ax, ay, dx, dy;
  int side;     // sign of the raw edge value at the triangle's interior (folded into dx, dy)
  bool on_edge_inside;  // whether a sample exactly on the edge belongs to this triangle
  double eval(double px, double py) const { return dx * (py - ay) - dy * (px - ax); }
};

bool make_edge(const ScreenVertex& p, const ScreenVertex& q, const ScreenVertex& opposite, Edge& e) {
  const ScreenVertex& a = lex_less(q, p) ? q : p;
  const ScreenVertex& b = lex_less(q, p) ? p : q;
  e.ax = a.u; e.ay = a.v; e.dx = b.u - a.u; e.dy = b.v - a.v;
  const double at_opposite = e.eval(opposite.u, opposite.v);
  if (!(at_opposite != 0.0) || !std::isfinite(at_opposite)) return false;
  e.side = at_opposite > 0.0 ? 1 : -1;
  // Tie rule: shift the sample by (eps, eps^2); the edge value changes by
  // -dy eps + dx eps^2, whose sign decides which of the two triangles owns the sample.
  const int shift_sign = e.dy != 0.0 ? (e.dy < 0.0 ? 1 : -1) : (e.dx > 0.0 ? 1 : -1);
  e.on_edge_inside = shift_sign == e.side;
  // Fold the side into the coefficients (negation is exact), so that the edge value
  // is positive inside; the shared edge's neighbour still gets the exact negative.
  if (e.side < 0) { e.dx = -e.dx; e.dy = -e.dy; }
  return true;
}

void raster_triangle(const ScreenVertex& A, const ScreenVertex& B, const ScreenVertex& C,
                     int32_t face_id, Scratch& s, Rect& touched) {
  const double min_u = std::min({A.u, B.u, C.u}), max_u = std::max({A.u, B.u, C.u});
  const double min_v = std::min({A.v, B.v, C.v}), max_v = std::max({A.v, B.v, C.v});
  if (!(max_u >= 0.0) || !(max_v >= 0.0) || !(min_u <= s.width - 1.0) || !(min_v <= s.height - 1.0)) return;
  const int x0 = std::max(0, static_cast<int>(std::ceil(min_u)));
  const int x1 = std::min(s.width - 1, static_cast<int>(std::floor(max_u)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(min_v)));
  const int y1 = std::min(s.height - 1, static_cast<int>(std::floor(max_v)));
  if (x1 < x0 || y1 < y0) return;
  Edge e[3];
  if (!make_edge(B, C, A, e[0]) || !make_edge(C, A, B, e[1]) || !make_edge(A, B, C, e[2])) return;
  // 1/z is affine in (u, v) over a planar triangle: plane through the three vertices.
  const double du1 = B.u - A.u, dv1 = B.v - A.v, du2 = C.u - A.u, dv2 = C.v - A.v;
  const double area = du1 * dv2 - dv1 * du2;
  if (!(area != 0.0)) return;
  const double diz1 = B.iz - A.iz, diz2 = C.iz - A.iz;
  const double gu = (diz1 * dv2 - diz2 * dv1) / area;
  const double gv = (diz2 * du1 - diz1 * du2) / area;
  touched.add(x0, y0, x1, y1);
  for (int y = y0; y <= y1; ++y) {
    const double py = y;
    float* zrow = s.inv_depth.data() + static_cast<size_t>(y) * static_cast<size_t>(s.width);
    int32_t* frow = s.face.data() + static_cast<size_t>(y) * static_cast<size_t>(s.width);
    const double row_iz = A.iz + gv * (py - A.v);
    const double r0 = e[0].dx * (py - e[0].ay), r1 = e[1].dx * (py - e[1].ay), r2 = e[2].dx * (py - e[2].ay);
    for (int x = x0; x <= x1; ++x) {
      const double px = x;
      const double v0 = r0 - e[0].dy * (px - e[0].ax);
      const double v1 = r1 - e[1].dy * (px - e[1].ax);
      const double v2 = r2 - e[2].dy * (px - e[2].ax);
      const bool inside = (v0 > 0.0 || (v0 == 0.0 && e[0].on_edge_inside)) &&
                          (v1 > 0.0 || (v1 == 0.0 && e[1].on_edge_inside)) &&
                          (v2 > 0.0 || (v2 == 0.0 && e[2].on_edge_inside));
      if (!inside) continue;
      const float iz = static_cast<float>(row_iz + gu * (px - A.u));
      if (iz > zrow[x]) {
        zrow[x] = iz;
        frow[x] = face_id;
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
  if (!(K.fx > 0.0) || !(K.fy > 0.0) || !std::isfinite(K.fx) || !std::isfinite(K.fy) ||
      !std::isfinite(K.cx) || !std::isfinite(K.cy) || !std::isfinite(K.skew)) {
    throw std::invalid_argument("K: focal lengths must be positive and all entries finite");
  }
}

int64_t RenderResult::pixel_count() const {
  return std::count(mask.begin(), mask.end(), uint8_t{255});
}

Renderer::Renderer(const io::Mesh& mesh) {
  io::Mesh checked = mesh;
  io::validate_mesh(checked);
  const auto n = static_cast<size_t>(checked.vertices.rows());
  positions_.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) positions_[3 * i + k] = static_cast<float>(checked.vertices(static_cast<Eigen::Index>(i), k));
  }
  if (checked.has_normals()) {
    normals_.resize(3 * n);
    for (size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) normals_[3 * i + k] = static_cast<float>(checked.normals(static_cast<Eigen::Index>(i), k));
    }
  }
  if (checked.has_colors()) colors_.assign(checked.colors.data(), checked.colors.data() + 3 * n);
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
  for (size_t i = 0; i < nv; ++i) {
    const double x = positions_[3 * i], y = positions_[3 * i + 1], z = positions_[3 * i + 2];
    const double cx = T(0, 0) * x + T(0, 1) * y + T(0, 2) * z + T(0, 3);
    const double cy = T(1, 0) * x + T(1, 1) * y + T(1, 2) * z + T(1, 3);
    const double cz = T(2, 0) * x + T(2, 1) * y + T(2, 2) * z + T(2, 3);
    s.cam[3 * i] = static_cast<float>(cx);
    s.cam[3 * i + 1] = static_cast<float>(cy);
    s.cam[3 * i + 2] = static_cast<float>(cz);
    if (cz >= znear) s.screen[i] = project(cx, cy, cz);
  }
  const bool want_normals = opt.normals || opt.color;
  if (want_normals && !normals_.empty()) {
    s.cam_normals.resize(3 * nv);
    for (size_t i = 0; i < nv; ++i) {
      const double x = normals_[3 * i], y = normals_[3 * i + 1], z = normals_[3 * i + 2];
      for (int k = 0; k < 3; ++k) s.cam_normals[3 * i + k] = static_cast<float>(T(k, 0) * x + T(k, 1) * y + T(k, 2) * z);
    }
  }

  Rect touched;
  const bool cull = opt.cull_back || (opt.auto_cull && closed_outward_);
  const size_t nf = faces_.size() / 3;
  for (size_t f = 0; f < nf; ++f) {
    const int32_t idx[3] = {faces_[3 * f], faces_[3 * f + 1], faces_[3 * f + 2]};
    const float* p[3] = {&s.cam[3 * static_cast<size_t>(idx[0])], &s.cam[3 * static_cast<size_t>(idx[1])],
                         &s.cam[3 * static_cast<size_t>(idx[2])]};
    const bool in_front[3] = {p[0][2] >= znear, p[1][2] >= znear, p[2][2] >= znear};
    const int n_front = in_front[0] + in_front[1] + in_front[2];
    if (n_front == 0) continue;
    if (cull) {
      const Eigen::Vector3f a(p[0][0], p[0][1], p[0][2]), b(p[1][0], p[1][1], p[1][2]), c(p[2][0], p[2][1], p[2][2]);
      if ((b - a).cross(c - a).dot(a) >= 0.0f) continue;  // normal points away from the camera
    }
    const auto fid = static_cast<int32_t>(f);
    if (n_front == 3) {
      raster_triangle(s.screen[static_cast<size_t>(idx[0])], s.screen[static_cast<size_t>(idx[1])],
                      s.screen[static_cast<size_t>(idx[2])], fid, s, touched);
      continue;
    }
    // Near-plane clipping (Sutherland-Hodgman against z = znear). The crossing point of
    // an edge is computed from its lower-index endpoint so that neighbours sharing the
    // edge get the bit-identical point.
    ScreenVertex poly[4];
    int np = 0;
    for (int k = 0; k < 3; ++k) {
      const int k2 = (k + 1) % 3;
      if (in_front[k]) poly[np++] = s.screen[static_cast<size_t>(idx[k])];
      if (in_front[k] != in_front[k2]) {
        const int lo = idx[k] < idx[k2] ? k : k2, hi = lo == k ? k2 : k;
        const double za = p[lo][2], zb = p[hi][2];
        const double t = (znear - za) / (zb - za);
        const double x = p[lo][0] + t * (p[hi][0] - p[lo][0]);
        const double y = p[lo][1] + t * (p[hi][1] - p[lo][1]);
        poly[np++] = project(x, y, znear);
      }
    }
    for (int k = 1; k + 1 < np; ++k) raster_triangle(poly[0], poly[k], poly[k + 1], fid, s, touched);
  }

  RenderResult r;
  r.image_width = opt.width;
  r.image_height = opt.height;
  if (touched.empty()) return r;
  // Tight bounding box of the covered pixels.
  Rect box;
  for (int y = touched.y0; y <= touched.y1; ++y) {
    const int32_t* frow = s.face.data() + static_cast<size_t>(y) * static_cast<size_t>(opt.width);
    for (int x = touched.x0; x <= touched.x1; ++x) {
      if (frow[x] >= 0) box.add(x, y, x, y);
    }
  }
  if (!box.empty()) {
    r.x0 = box.x0;
    r.y0 = box.y0;
    r.width = box.x1 - box.x0 + 1;
    r.height = box.y1 - box.y0 + 1;
    const size_t npx = static_cast<size_t>(r.width) * static_cast<size_t>(r.height);
    r.depth.assign(npx, 0.0f);
    r.depth_mm.assign(npx, 0);
    r.mask.assign(npx, 0);
    if (opt.normals) r.normals.assign(3 * npx, 0.0f);
    if (opt.color) r.color.assign(3 * npx, 0);
    const bool has_n = !normals_.empty(), has_c = !colors_.empty();
    int32_t cached_face = -1;
    const int32_t* ids = nullptr;
    Eigen::Vector3f face_n = Eigen::Vector3f::Zero(), face_a = face_n, face_q = face_n, face_unit = face_n;
    for (int y = box.y0; y <= box.y1; ++y) {
      const size_t row = static_cast<size_t>(y) * static_cast<size_t>(opt.width);
      const double yn = (y - K.cy) / K.fy;
      for (int x = box.x0; x <= box.x1; ++x) {
        const int32_t f = s.face[row + static_cast<size_t>(x)];
        if (f < 0) continue;
        const size_t o = static_cast<size_t>(y - box.y0) * static_cast<size_t>(r.width) + static_cast<size_t>(x - box.x0);
        const float z = 1.0f / s.inv_depth[row + static_cast<size_t>(x)];
        r.depth[o] = z;
        const double mm = static_cast<double>(z) * 1000.0 + 0.5;  // round half up (z > 0)
        r.depth_mm[o] = mm < 65536.0 ? static_cast<uint16_t>(mm) : 0;
        r.mask[o] = 255;
        if (!want_normals) continue;
        // Exact barycentrics of the pixel ray's hit on the original triangle
        // (Moeller-Trumbore with the ray d from the camera centre, rearranged so that
        // only three dot products with d remain per pixel: with e1 = p1 - p0,
        // e2 = p2 - p0, N = e1 x e2: det = -d.N, b1 = d.(e2 x -p0) / det,
        // b2 = d.(-p0 x e1) / det). Face terms are cached while the face repeats.
        if (f != cached_face) {
          cached_face = f;
          ids = &faces_[3 * static_cast<size_t>(f)];
          const Eigen::Map<const Eigen::Vector3f> p0(&s.cam[3 * static_cast<size_t>(ids[0])]);
          const Eigen::Map<const Eigen::Vector3f> p1(&s.cam[3 * static_cast<size_t>(ids[1])]);
          const Eigen::Map<const Eigen::Vector3f> p2(&s.cam[3 * static_cast<size_t>(ids[2])]);
          const Eigen::Vector3f e1 = p1 - p0, e2 = p2 - p0, minus_p0 = -p0;
          face_n = e1.cross(e2);
          face_a = e2.cross(minus_p0);
          face_q = minus_p0.cross(e1);
          const float len = face_n.norm();
          face_unit = len > 0.0f ? Eigen::Vector3f(face_n / len) : Eigen::Vector3f(0, 0, -1);
          if (face_unit.dot(p0) > 0.0f) face_unit = -face_unit;  // towards the camera
        }
        const double xn = (x - K.cx - K.skew * yn) / K.fx;
        const Eigen::Vector3f d(static_cast<float>(xn), static_cast<float>(yn), 1.0f);
        float b1 = 1.0f / 3.0f, b2 = 1.0f / 3.0f;
        const float det = -d.dot(face_n);
        if (std::abs(det) > 1e-20f) {
          b1 = std::clamp(d.dot(face_a) / det, 0.0f, 1.0f);
          b2 = std::clamp(d.dot(face_q) / det, 0.0f, 1.0f);
          if (b1 + b2 > 1.0f) { const float sum = b1 + b2; b1 /= sum; b2 /= sum; }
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
          if (have_n) n /= len;
        }
        if (!have_n) n = face_unit;
        if (opt.normals) {
          r.normals[3 * o] = n.x(); r.normals[3 * o + 1] = n.y(); r.normals[3 * o + 2] = n.z();
        }
        if (opt.color) {
          const float shade = opt.shade ? kAmbient + (1.0f - kAmbient) * std::abs(n.dot(d)) / d.norm() : 1.0f;
          for (int k = 0; k < 3; ++k) {
            float base = kDefaultGrey;
            if (has_c) {
              base = b0 * colors_[3 * static_cast<size_t>(ids[0]) + k] + b1 * colors_[3 * static_cast<size_t>(ids[1]) + k] +
                     b2 * colors_[3 * static_cast<size_t>(ids[2]) + k];
            }
            r.color[3 * o + static_cast<size_t>(k)] = static_cast<uint8_t>(std::min(255.0f, base * shade + 0.5f));
          }
        }
      }
    }
  }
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

std::vector<RenderResult> Renderer::render_many(const std::vector<Eigen::Matrix4d>& poses,
                                                const Intrinsics& K, const RenderOptions& opt,
                                                int threads) const {
  validate_options(opt);
  validate_intrinsics(K);
  // Validate every pose up front so a bad one fails before any work (and off-thread
  // exceptions never need to cross threads).
  std::vector<Eigen::Matrix4d> checked(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    checked[i] = geometry::validate_rigid(poses[i], "T_cam_obj[" + std::to_string(i) + "]");
  }
  std::vector<RenderResult> results(poses.size());
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<size_t>(static_cast<size_t>(threads), std::max<size_t>(1, poses.size())));
  std::atomic<size_t> next{0};
  std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
  auto work = [&](int t) {
    try {
      for (size_t i = next++; i < checked.size(); i = next++) results[i] = render(checked[i], K, opt);
    } catch (...) {  // e.g. std::bad_alloc: rethrown on the calling thread
      errors[static_cast<size_t>(t)] = std::current_exception();
      next = checked.size();
    }
  };
  if (threads <= 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work, t);
    for (auto& th : pool) th.join();
  }
  for (const auto& e : errors) if (e) std::rethrow_exception(e);
  return results;
}

}  // namespace posemotion::render
