#include "render/raster.hpp"

#include "geometry/cpu_features.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define POSEMOTION_RASTER_X86 1
#endif

namespace posemotion::render {
namespace {

bool lex_less(const ScreenVertex& a, const ScreenVertex& b) { return a.u < b.u || (a.u == b.u && a.v < b.v); }

// One edge of a triangle in canonical orientation (a lexicographically before b), so
// that the two triangles sharing it evaluate bit-identical edge values (negated).
struct Edge {
  double ax, ay, dx, dy;
  bool on_edge_inside;  // whether a sample exactly on the edge belongs to this triangle
  double eval(double px, double py) const { return dx * (py - ay) - dy * (px - ax); }
};

__attribute__((always_inline)) inline bool make_edge(const ScreenVertex& p, const ScreenVertex& q,
                                                     const ScreenVertex& opposite, Edge& e) {
  const bool swap = lex_less(q, p);
  const ScreenVertex& a = swap ? q : p;
  const ScreenVertex& b = swap ? p : q;
  e.ax = a.u;
  e.ay = a.v;
  e.dx = b.u - a.u;
  e.dy = b.v - a.v;
  const double at_opposite = e.eval(opposite.u, opposite.v);
  if (!(at_opposite != 0.0) || !std::isfinite(at_opposite)) return false;
  const bool side_positive = at_opposite > 0.0;
  // Tie rule: shift the sample by (eps, eps^2); the edge value changes by
  // -dy eps + dx eps^2, whose sign decides which of the two triangles owns the sample.
  const bool shift_positive = e.dy != 0.0 ? e.dy < 0.0 : e.dx > 0.0;
  e.on_edge_inside = shift_positive == side_positive;
  // Fold the side into the coefficients (negation is exact), so that the edge value
  // is positive inside; the shared edge's neighbour still gets the exact negative.
  if (!side_positive) {
    e.dx = -e.dx;
    e.dy = -e.dy;
  }
  return true;
}

// Everything both loops need: pixel box, edges, 1/z plane.
struct Setup {
  int x0, x1, y0, y1;
  Edge e[3];
  double area = 0.0, gu = 0.0, gv = 0.0;
};

inline bool pixel_box(const ScreenVertex& A, const ScreenVertex& B, const ScreenVertex& C, const RasterTarget& t,
                      Setup& s);

// The pixel box to raster: the caller's (already clipped) or the triangle's own; false when empty.
__attribute__((always_inline)) inline bool raster_box(const ScreenVertex& A, const ScreenVertex& B,
                                                      const ScreenVertex& C, const RasterTarget& t, const Rect* box,
                                                      Setup& s) {
  if (!box) return pixel_box(A, B, C, t, s);
  s.x0 = box->x0;
  s.y0 = box->y0;
  s.x1 = box->x1;
  s.y1 = box->y1;
  return true;
}

__attribute__((always_inline)) inline bool setup_triangle(const ScreenVertex& A, const ScreenVertex& B,
                                                          const ScreenVertex& C, const RasterTarget& t, const Rect* box,
                                                          Setup& s) {
  if (!raster_box(A, B, C, t, box, s)) return false;
  if (!make_edge(B, C, A, s.e[0]) || !make_edge(C, A, B, s.e[1]) || !make_edge(A, B, C, s.e[2])) return false;
  const double du1 = B.u - A.u, dv1 = B.v - A.v, du2 = C.u - A.u, dv2 = C.v - A.v;
  s.area = du1 * dv2 - dv1 * du2;
  return s.area != 0.0;
}

inline bool pixel_box(const ScreenVertex& A, const ScreenVertex& B, const ScreenVertex& C, const RasterTarget& t,
                      Setup& s) {
  const double min_u = std::min({A.u, B.u, C.u}), max_u = std::max({A.u, B.u, C.u});
  const double min_v = std::min({A.v, B.v, C.v}), max_v = std::max({A.v, B.v, C.v});
  if (!(max_u >= 0.0) || !(max_v >= 0.0) || !(min_u <= t.width - 1.0) || !(min_v <= t.height - 1.0)) return false;
  // Clamped before the conversion to int (vertices may project far off-screen).
  s.x0 = static_cast<int>(std::max(0.0, std::ceil(min_u)));
  s.x1 = static_cast<int>(std::min(t.width - 1.0, std::floor(max_u)));
  s.y0 = static_cast<int>(std::max(0.0, std::ceil(min_v)));
  s.y1 = static_cast<int>(std::min(t.height - 1.0, std::floor(max_v)));
  return s.x1 >= s.x0 && s.y1 >= s.y0;
}

// 1/z is affine in (u, v) over a planar triangle: the plane through the three vertices.
// Computed only once a pixel is covered (most sub-pixel triangles cover none).
inline void depth_plane(const ScreenVertex& A, const ScreenVertex& B, const ScreenVertex& C, Setup& s) {
  const double du1 = B.u - A.u, dv1 = B.v - A.v, du2 = C.u - A.u, dv2 = C.v - A.v;
  const double diz1 = B.iz - A.iz, diz2 = C.iz - A.iz;
  s.gu = (diz1 * dv2 - diz2 * dv1) / s.area;
  s.gv = (diz2 * du1 - diz1 * du2) / s.area;
}

#ifdef POSEMOTION_RASTER_X86
// Four pixels of a row per step. Every value is computed with the scalar loop's double
// operations in the same order (AVX without FMA rounds each one identically), so the
// buffers are bit-identical to raster_triangle_scalar's.
//
// The three edges are set up together, one per lane, with make_edge's operations (blends
// instead of its branches, which mispredict on small triangles).
__attribute__((target("avx2"), always_inline)) inline bool make_edges_avx2(const ScreenVertex& A, const ScreenVertex& B,
                                                                           const ScreenVertex& C, Setup& s) {
  // Edge k runs from p to q with `o` opposite: (B, C; A), (C, A; B), (A, B; C); lane 3 repeats lane 0.
  const __m256d pu = _mm256_set_pd(B.u, A.u, C.u, B.u), pv = _mm256_set_pd(B.v, A.v, C.v, B.v);
  const __m256d qu = _mm256_set_pd(C.u, B.u, A.u, C.u), qv = _mm256_set_pd(C.v, B.v, A.v, C.v);
  const __m256d ou = _mm256_set_pd(A.u, C.u, B.u, A.u), ov = _mm256_set_pd(A.v, C.v, B.v, A.v);
  const __m256d zero = _mm256_setzero_pd();
  const __m256d swap =
      _mm256_or_pd(_mm256_cmp_pd(qu, pu, _CMP_LT_OQ),
                   _mm256_and_pd(_mm256_cmp_pd(qu, pu, _CMP_EQ_OQ), _mm256_cmp_pd(qv, pv, _CMP_LT_OQ)));
  const __m256d au = _mm256_blendv_pd(pu, qu, swap), av = _mm256_blendv_pd(pv, qv, swap);
  const __m256d bu = _mm256_blendv_pd(qu, pu, swap), bv = _mm256_blendv_pd(qv, pv, swap);
  __m256d dx = _mm256_sub_pd(bu, au), dy = _mm256_sub_pd(bv, av);
  const __m256d at = _mm256_sub_pd(_mm256_mul_pd(dx, _mm256_sub_pd(ov, av)), _mm256_mul_pd(dy, _mm256_sub_pd(ou, au)));
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d finite = _mm256_cmp_pd(_mm256_andnot_pd(sign, at), _mm256_set1_pd(HUGE_VAL), _CMP_LT_OQ);
  const __m256d valid = _mm256_and_pd(finite, _mm256_cmp_pd(at, zero, _CMP_NEQ_OQ));
  if ((_mm256_movemask_pd(valid) & 7) != 7) return false;
  const __m256d side_positive = _mm256_cmp_pd(at, zero, _CMP_GT_OQ);
  const __m256d shift_positive = _mm256_blendv_pd(
      _mm256_cmp_pd(dx, zero, _CMP_GT_OQ), _mm256_cmp_pd(dy, zero, _CMP_LT_OQ), _mm256_cmp_pd(dy, zero, _CMP_NEQ_OQ));
  // on_edge_inside = (shift_positive == side_positive); negation = flipping the sign bit.
  const __m256d tie =
      _mm256_xor_pd(_mm256_xor_pd(shift_positive, side_positive), _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
  const __m256d flip = _mm256_andnot_pd(side_positive, sign);
  dx = _mm256_xor_pd(dx, flip);
  dy = _mm256_xor_pd(dy, flip);
  alignas(32) double v_ax[4], v_ay[4], v_dx[4], v_dy[4], v_tie[4];
  _mm256_store_pd(v_ax, au);
  _mm256_store_pd(v_ay, av);
  _mm256_store_pd(v_dx, dx);
  _mm256_store_pd(v_dy, dy);
  _mm256_store_pd(v_tie, tie);
  for (int k = 0; k < 3; ++k) {
    s.e[k].ax = v_ax[k];
    s.e[k].ay = v_ay[k];
    s.e[k].dx = v_dx[k];
    s.e[k].dy = v_dy[k];
    s.e[k].on_edge_inside = std::signbit(v_tie[k]);  // all-ones lanes are negative NaNs
  }
  return true;
}

__attribute__((target("avx2"))) void raster_avx2_impl(const ScreenVertex& A, const ScreenVertex& B,
                                                      const ScreenVertex& C, int32_t face_id, const RasterTarget& t,
                                                      Rect& touched, const Rect* box) {
  Setup s;
  if (!raster_box(A, B, C, t, box, s)) return;
  if (!make_edges_avx2(A, B, C, s)) return;
  {
    const double du1 = B.u - A.u, dv1 = B.v - A.v, du2 = C.u - A.u, dv2 = C.v - A.v;
    s.area = du1 * dv2 - dv1 * du2;
    if (!(s.area != 0.0)) return;
  }
  touched.add(s.x0, s.y0, s.x1, s.y1);
  const __m256d lane = _mm256_set_pd(3.0, 2.0, 1.0, 0.0), zero = _mm256_setzero_pd();
  __m256d dy[3], ax[3], tie[3];
  for (int k = 0; k < 3; ++k) {
    dy[k] = _mm256_set1_pd(s.e[k].dy);
    ax[k] = _mm256_set1_pd(s.e[k].ax);
    tie[k] = _mm256_castsi256_pd(_mm256_set1_epi64x(s.e[k].on_edge_inside ? -1 : 0));
  }
  const __m256d au = _mm256_set1_pd(A.u), last = _mm256_set1_pd(s.x1);
  __m256d gu = zero;
  bool have_plane = false;
  const __m128i fid = _mm_set1_epi32(face_id);
  for (int y = s.y0; y <= s.y1; ++y) {
    const double py = y;
    float* zrow = t.inv_depth + static_cast<size_t>(y) * static_cast<size_t>(t.width);
    int32_t* frow = t.face + static_cast<size_t>(y) * static_cast<size_t>(t.width);
    __m256d row_iz = zero;
    __m256d r[3];
    for (int k = 0; k < 3; ++k) r[k] = _mm256_set1_pd(s.e[k].dx * (py - s.e[k].ay));
    for (int x = s.x0; x <= s.x1; x += 4) {
      const __m256d px = _mm256_add_pd(_mm256_set1_pd(x), lane);  // exact small integers
      __m256d in = _mm256_cmp_pd(px, last, _CMP_LE_OQ);
      for (int k = 0; k < 3; ++k) {
        const __m256d v = _mm256_sub_pd(r[k], _mm256_mul_pd(dy[k], _mm256_sub_pd(px, ax[k])));
        const __m256d inside =
            _mm256_or_pd(_mm256_cmp_pd(v, zero, _CMP_GT_OQ), _mm256_and_pd(_mm256_cmp_pd(v, zero, _CMP_EQ_OQ), tie[k]));
        in = _mm256_and_pd(in, inside);
      }
      if (_mm256_movemask_pd(in) == 0) continue;
      if (!have_plane) {
        have_plane = true;
        depth_plane(A, B, C, s);
        gu = _mm256_set1_pd(s.gu);
      }
      // (the same double expression as the scalar loop's row_iz; recomputed per covered
      // vector, which costs less than a per-row flag for these small triangles)
      row_iz = _mm256_set1_pd(A.iz + s.gv * (py - A.v));
      // All-ones lanes are NaNs, which convert to 0x80000000 (sign bit set); zero lanes
      // to 0: a 32-bit lane mask for maskload/maskstore.
      const __m128i in32 = _mm256_cvtpd_epi32(in);
      const __m128 iz = _mm256_cvtpd_ps(_mm256_add_pd(row_iz, _mm256_mul_pd(gu, _mm256_sub_pd(px, au))));
      const __m128 old = _mm_maskload_ps(zrow + x, in32);
      const __m128i old_face = _mm_maskload_epi32(frow + x, in32);
      const __m128i tie = _mm_and_si128(_mm_castps_si128(_mm_cmpeq_ps(iz, old)), _mm_cmpgt_epi32(old_face, fid));
      const __m128i nearer = _mm_and_si128(in32, _mm_or_si128(_mm_castps_si128(_mm_cmpgt_ps(iz, old)), tie));
      _mm_maskstore_ps(zrow + x, nearer, iz);
      _mm_maskstore_epi32(frow + x, nearer, fid);
    }
  }
}
#endif

std::atomic<bool> g_force_scalar{false};

}  // namespace

void raster_triangle_scalar(const ScreenVertex& A, const ScreenVertex& B, const ScreenVertex& C, int32_t face_id,
                            const RasterTarget& t, Rect& touched, const Rect* box) {
  Setup s;
  if (!setup_triangle(A, B, C, t, box, s)) return;
  depth_plane(A, B, C, s);
  touched.add(s.x0, s.y0, s.x1, s.y1);
  const Edge* e = s.e;
  for (int y = s.y0; y <= s.y1; ++y) {
    const double py = y;
    float* zrow = t.inv_depth + static_cast<size_t>(y) * static_cast<size_t>(t.width);
    int32_t* frow = t.face + static_cast<size_t>(y) * static_cast<size_t>(t.width);
    const double row_iz = A.iz + s.gv * (py - A.v);
    const double r0 = e[0].dx * (py - e[0].ay), r1 = e[1].dx * (py - e[1].ay), r2 = e[2].dx * (py - e[2].ay);
    for (int x = s.x0; x <= s.x1; ++x) {
      const double px = x;
      const double v0 = r0 - e[0].dy * (px - e[0].ax);
      const double v1 = r1 - e[1].dy * (px - e[1].ax);
      const double v2 = r2 - e[2].dy * (px - e[2].ax);
      const bool inside = (v0 > 0.0 || (v0 == 0.0 && e[0].on_edge_inside)) &&
                          (v1 > 0.0 || (v1 == 0.0 && e[1].on_edge_inside)) &&
                          (v2 > 0.0 || (v2 == 0.0 && e[2].on_edge_inside));
      if (!inside) continue;
      const float iz = static_cast<float>(row_iz + s.gu * (px - A.u));
      if (iz > zrow[x] || (iz == zrow[x] && face_id < frow[x])) {
        zrow[x] = iz;
        frow[x] = face_id;
      }
    }
  }
}

RasterFn raster_triangle_avx2() {
#ifdef POSEMOTION_RASTER_X86
  if (geometry::cpu_has_avx2()) return raster_avx2_impl;
#endif
  return nullptr;
}

RasterFn active_raster() {
  if (g_force_scalar.load(std::memory_order_relaxed)) return raster_triangle_scalar;
  static const RasterFn simd = raster_triangle_avx2();
  return simd ? simd : raster_triangle_scalar;
}

void force_scalar_raster(bool scalar) { g_force_scalar.store(scalar, std::memory_order_relaxed); }

}  // namespace posemotion::render
