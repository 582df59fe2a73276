#pragma once
// Triangle rasterisation into a 1/z buffer and a face-id buffer (the raster pass of
// renderer.cpp; attributes are resolved afterwards, per visible pixel only).
//
// Exactness rules (see renderer.hpp): edge functions in double precision, every shared
// edge evaluated in one canonical vertex order with ties broken by a fixed infinitesimal
// shift of the sample point (watertight: no gaps, no double coverage); 1/z interpolated
// linearly in screen space (exact for a planar triangle under perspective); a pixel takes a
// triangle when its 1/z (rounded to float) is larger, or equal with a smaller face id: the
// buffers keep the lexicographic maximum of (1/z, -face id) over the covering triangles,
// which does not depend on the order in which triangles are drawn (renderer.cpp draws
// front-facing ones first) and equals drawing in mesh order with "first one wins a tie".
//
// Two implementations give bit-identical buffers: a scalar loop and an AVX2 loop over four
// pixels of a row (the same double operations, no FMA contraction, so the same roundings).
// The AVX2 one is used when the CPU has it; tests compare the two.
#include <cstdint>
#include <vector>

namespace posemotion::render {

struct ScreenVertex {
  double u, v, iz;  // pixel coordinates and 1/z
};

// Inclusive pixel rectangle; empty while x1 < x0.
struct Rect {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  bool empty() const { return x1 < x0 || y1 < y0; }
  void add(int ax0, int ay0, int ax1, int ay1) {
    if (ax0 < x0) x0 = ax0;
    if (ay0 < y0) y0 = ay0;
    if (ax1 > x1) x1 = ax1;
    if (ay1 > y1) y1 = ay1;
  }
};

// Full-image buffers, row-major, `width` pixels a row. Empty pixels: inv_depth 0, face -1.
struct RasterTarget {
  int width = 0, height = 0;
  float* inv_depth = nullptr;
  int32_t* face = nullptr;
};

// Rasterises triangle (A, B, C) with id face_id; `touched` grows by the pixel rectangle
// the triangle may have written. Degenerate, off-screen and pixel-centre-free triangles
// return without work. `box`, when not null, is the triangle's pixel-centre box clipped to
// the image (x0, y0, x1, y1 inclusive; the caller computed it already), else it is computed.
using RasterFn = void (*)(const ScreenVertex& A, const ScreenVertex& B, const ScreenVertex& C, int32_t face_id,
                          const RasterTarget& t, Rect& touched, const Rect* box);

void raster_triangle_scalar(const ScreenVertex& A, const ScreenVertex& B, const ScreenVertex& C, int32_t face_id,
                            const RasterTarget& t, Rect& touched, const Rect* box);
// Null when the CPU (or compiler) has no AVX2.
RasterFn raster_triangle_avx2();

// The implementation render() uses: AVX2 when available unless forced to scalar (tests).
RasterFn active_raster();
void force_scalar_raster(bool scalar);

}  // namespace posemotion::render
