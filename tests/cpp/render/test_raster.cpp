// The AVX2 raster loop must give bit-identical buffers to the scalar one (same double
// operations, same roundings), on random triangles with vertices on pixel centres and
// edges through them (the tie rule), and on whole renders of a real model.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "io/mesh.hpp"
#include "render/raster.hpp"
#include "render/renderer.hpp"
#include "render/views.hpp"

using namespace posemotion;
using render::RasterTarget;
using render::Rect;
using render::ScreenVertex;

namespace {
struct Buffers {
  int w, h;
  std::vector<float> z;
  std::vector<int32_t> face;
  Buffers(int w_, int h_)
      : w(w_), h(h_), z(static_cast<size_t>(w_ * h_), 0.0f), face(static_cast<size_t>(w_ * h_), -1) {}
  RasterTarget target() { return RasterTarget{w, h, z.data(), face.data()}; }
};

// Restores the default (SIMD when available) even when a test fails.
struct ScalarGuard {
  explicit ScalarGuard(bool scalar) { render::force_scalar_raster(scalar); }
  ~ScalarGuard() { render::force_scalar_raster(false); }
};
}  // namespace

TEST(Raster, Avx2MatchesScalarBitForBitOnRandomTriangles) {
  const render::RasterFn simd = render::raster_triangle_avx2();
  if (!simd) GTEST_SKIP() << "no AVX2 on this CPU";
  std::mt19937 rng(7);
  // Coordinates on a half-pixel grid hit pixel centres and make edges pass through them
  // exactly; continuous ones test the general case. Some vertices lie off-screen.
  std::uniform_int_distribution<int> grid(-20, 2 * 67 + 20);
  std::uniform_real_distribution<double> cont(-10.0, 77.0), iz(1.0, 3.0);
  Buffers a(67, 45), b(67, 45);
  Rect ta, tb;
  int drawn = 0;
  for (int i = 0; i < 4000; ++i) {
    ScreenVertex v[3];
    for (auto& p : v) {
      if (i % 2) p = ScreenVertex{0.5 * grid(rng), 0.5 * grid(rng) * 45.0 / 67.0, iz(rng)};
      else p = ScreenVertex{cont(rng), cont(rng) * 45.0 / 67.0, iz(rng)};
    }
    // Small triangles as well as large ones.
    if (i % 3 == 0)
      for (int k = 1; k < 3; ++k) {
        v[k].u = v[0].u + 0.1 * (v[k].u - v[0].u);
        v[k].v = v[0].v + 0.1 * (v[k].v - v[0].v);
      }
    render::raster_triangle_scalar(v[0], v[1], v[2], i, a.target(), ta, nullptr);
    simd(v[0], v[1], v[2], i, b.target(), tb, nullptr);
  }
  for (size_t k = 0; k < a.face.size(); ++k) drawn += a.face[k] >= 0;
  EXPECT_GT(drawn, 2000);
  EXPECT_EQ(0, std::memcmp(a.z.data(), b.z.data(), a.z.size() * sizeof(float)));
  EXPECT_EQ(a.face, b.face);
  EXPECT_EQ(ta.x0, tb.x0);
  EXPECT_EQ(ta.y0, tb.y0);
  EXPECT_EQ(ta.x1, tb.x1);
  EXPECT_EQ(ta.y1, tb.y1);
}

TEST(Raster, SimdAndScalarRendersOfARealModelAreIdentical) {
  const io::Mesh mesh =
      io::load_mesh(std::string(POSEMOTION_SOURCE_DIR) + "/tests/data/lmo_sample/models/obj_000001.ply", 0.001);
  const render::Renderer renderer(mesh);
  const render::Intrinsics K{572.4114, 573.57043, 325.2611, 242.04899, 0.0};
  render::ViewSpec spec;
  spec.n = 6;
  spec.radii = {0.12, 0.4};  // 0.12 m: the model crosses the 0.1 m near plane in some views
  spec.inplane = {0.3};
  render::RenderOptions opt;
  opt.znear = 0.1;
  int clipped = 0;
  for (const auto& T : render::sample_views(spec).T_cam_obj) {
    render::RenderResult simd, scalar;
    {
      ScalarGuard g(false);
      simd = renderer.render(T, K, opt);
    }
    {
      ScalarGuard g(true);
      scalar = renderer.render(T, K, opt);
    }
    ASSERT_GT(simd.pixel_count(), 100);
    EXPECT_EQ(simd.x0, scalar.x0);
    EXPECT_EQ(simd.y0, scalar.y0);
    EXPECT_EQ(simd.width, scalar.width);
    EXPECT_EQ(simd.height, scalar.height);
    EXPECT_EQ(simd.depth, scalar.depth);
    EXPECT_EQ(simd.mask, scalar.mask);
    EXPECT_EQ(simd.color, scalar.color);
    EXPECT_EQ(simd.normals, scalar.normals);
    float zmin = 1e9f;
    for (float z : simd.depth)
      if (z > 0) zmin = std::min(zmin, z);
    clipped += zmin < 0.1f * 1.001f;  // something drawn right at the near plane
  }
  EXPECT_GT(clipped, 0);
}

TEST(Raster, CoincidentTrianglesFirstInMeshOrderWinsWhateverTheirFacing) {
  // Two copies of one square, red then blue. Back-facing triangles are drawn in a second
  // pass, so without the face-id tie rule a back-facing red copy would lose to the blue one.
  for (bool red_reversed : {false, true}) {  // one of the two copies faces away in each case
    io::Mesh m;
    m.vertices.resize(8, 3);
    m.vertices << -0.1, -0.1, 0, 0.1, -0.1, 0, 0.1, 0.1, 0, -0.1, 0.1, 0, -0.1, -0.1, 0, 0.1, -0.1, 0, 0.1, 0.1, 0,
        -0.1, 0.1, 0;
    m.colors.resize(8, 3);
    for (int i = 0; i < 8; ++i) m.colors.row(i) << (i < 4 ? 200 : 0), 0, (i < 4 ? 0 : 200);
    m.faces.resize(4, 3);
    if (red_reversed) m.faces << 0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7;
    else m.faces << 0, 1, 2, 0, 2, 3, 4, 6, 5, 4, 7, 6;
    render::RenderOptions opt;
    opt.shade = false;
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T(2, 3) = 0.5;
    for (bool scalar : {false, true}) {
      ScalarGuard g(scalar);
      const render::RenderResult r = render::Renderer(m).render(T, render::Intrinsics{500, 500, 319.5, 239.5, 0}, opt);
      ASSERT_EQ(r.pixel_count(), 200 * 200);
      for (size_t i = 0; i < r.mask.size(); ++i) {
        ASSERT_EQ(r.color[3 * i], 200) << i << (red_reversed ? " red winding reversed" : " blue winding reversed");
        ASSERT_EQ(r.color[3 * i + 2], 0);
      }
    }
  }
}
