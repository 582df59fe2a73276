// Exactness of the rasterizer against analytic scenes: planes, a box, near-plane
// clipping, watertightness, perspective-correct attributes, determinism, bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "render/renderer.hpp"

using namespace posemotion;
using render::Intrinsics;
using render::Renderer;
using render::RenderOptions;
using render::RenderResult;

namespace {
const Intrinsics kK{500.0, 500.0, 319.5, 239.5, 0.0};

io::Mesh quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  io::Mesh m;
  m.vertices.resize(4, 3);
  m.vertices.row(0) = a;
  m.vertices.row(1) = b;
  m.vertices.row(2) = c;
  m.vertices.row(3) = d;
  m.faces.resize(2, 3);
  m.faces << 0, 1, 2, 0, 2, 3;
  return m;
}

io::Mesh box(double half) {
  io::Mesh m;
  m.vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    m.vertices.row(i) << (i & 1 ? half : -half), (i & 2 ? half : -half), (i & 4 ? half : -half);
  m.faces.resize(12, 3);
  m.faces << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  return m;
}

Eigen::Matrix4d pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t;
  return T;
}

Eigen::Vector3d ray(int u, int v, const Intrinsics& K = kK) {
  const double y = (v - K.cy) / K.fy;
  return Eigen::Vector3d((u - K.cx - K.skew * y) / K.fx, y, 1.0);
}

// Crop accessors in full-image coordinates.
bool in_mask(const RenderResult& r, int u, int v) {
  if (u < r.x0 || v < r.y0 || u >= r.x0 + r.width || v >= r.y0 + r.height) return false;
  return r.mask[static_cast<size_t>((v - r.y0) * r.width + (u - r.x0))] == 255;
}
float depth_at(const RenderResult& r, int u, int v) {
  return r.depth[static_cast<size_t>((v - r.y0) * r.width + (u - r.x0))];
}
Eigen::Vector3f normal_at(const RenderResult& r, int u, int v) {
  const size_t o = 3 * static_cast<size_t>((v - r.y0) * r.width + (u - r.x0));
  return Eigen::Vector3f(r.normals[o], r.normals[o + 1], r.normals[o + 2]);
}
bool interior(const RenderResult& r, int u, int v, int margin) {
  for (int dv = -margin; dv <= margin; ++dv)
    for (int du = -margin; du <= margin; ++du)
      if (!in_mask(r, u + du, v + dv)) return false;
  return true;
}
template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no error>";
}
}  // namespace

TEST(Renderer, FrontoParallelSquareDepthAreaAndNormals) {
  const io::Mesh m = quad({-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0});
  const RenderResult r = Renderer(m).render(pose(Eigen::Matrix3d::Identity(), {0, 0, 0.5}), kK, RenderOptions{});
  // Projected square: u, v in [319.5 - 100, 319.5 + 100] -> exactly 200 x 200 pixel centres.
  EXPECT_EQ(r.pixel_count(), 200 * 200);
  EXPECT_EQ(r.x0, 220);
  EXPECT_EQ(r.y0, 140);
  EXPECT_EQ(r.width, 200);
  EXPECT_EQ(r.height, 200);
  for (size_t i = 0; i < r.depth.size(); ++i) {
    EXPECT_NEAR(r.depth[i], 0.5, 1e-6);
    EXPECT_EQ(r.depth_mm[i], 500);
  }
  const Eigen::Vector3f n = normal_at(r, 300, 200);
  EXPECT_NEAR((n - Eigen::Vector3f(0, 0, -1)).norm(), 0.0f, 1e-6f);  // face normal, towards the camera
}

TEST(Renderer, TiltedPlaneDepthAndNormalMatchRayPlaneIntersection) {
  const io::Mesh m = quad({-0.15, -0.15, 0}, {0.15, -0.15, 0}, {0.15, 0.15, 0}, {-0.15, 0.15, 0});
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  const Eigen::Vector3d t(0.03, -0.02, 0.6);
  const RenderResult r = Renderer(m).render(pose(R, t), kK, RenderOptions{});
  Eigen::Vector3d n = R.col(2);
  if (n.dot(t) > 0) n = -n;
  int checked = 0;
  double worst = 0.0;
  for (int v = r.y0; v < r.y0 + r.height; ++v) {
    for (int u = r.x0; u < r.x0 + r.width; ++u) {
      if (!interior(r, u, v, 1)) continue;
      const Eigen::Vector3d d = ray(u, v);
      const double z = n.dot(t) / n.dot(d);  // ray-plane intersection, d.z = 1
      worst = std::max(worst, std::abs(depth_at(r, u, v) - z));
      EXPECT_LT((normal_at(r, u, v).cast<double>() - n).norm(), 1e-5);
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000);
  EXPECT_LT(worst, 0.5e-3);
  EXPECT_LT(worst, 1e-5);  // in fact float precision
}

TEST(Renderer, SkewedIntrinsicsFollowTheFullK) {
  const io::Mesh m = quad({-0.15, -0.15, 0}, {0.15, -0.15, 0}, {0.15, 0.15, 0}, {-0.15, 0.15, 0});
  const Intrinsics K{520.0, 480.0, 330.0, 250.0, 40.0};
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.0, 0.01, 0.7);
  const RenderResult r = Renderer(m).render(pose(R, t), K, RenderOptions{});
  const Eigen::Vector3d n = R.col(2);
  int64_t analytic = 0, disagree = 0;
  double worst = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d d = ray(u, v, K);
      const double z = n.dot(t) / n.dot(d);
      const Eigen::Vector3d p = R.transpose() * (z * d - t);
      const bool hit = z > 0 && std::abs(p.x()) <= 0.15 && std::abs(p.y()) <= 0.15;
      analytic += hit;
      disagree += hit != in_mask(r, u, v);
      if (hit && interior(r, u, v, 1)) worst = std::max(worst, std::abs(depth_at(r, u, v) - z));
    }
  }
  EXPECT_GT(analytic, 20000);
  EXPECT_LE(disagree, 2);
  EXPECT_LT(worst, 1e-5);
}

TEST(Renderer, BoxDepthAndMaskMatchRayCasting) {
  const double half = 0.05;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 0.5).normalized())).toRotationMatrix();
  const Eigen::Vector3d t(0.02, -0.01, 0.45);
  const RenderResult r = Renderer(box(half)).render(pose(R, t), kK, RenderOptions{});
  int64_t analytic_pixels = 0, disagree = 0;
  double worst = 0.0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      // Slab test in the object frame.
      const Eigen::Vector3d o = -R.transpose() * t, d = R.transpose() * ray(u, v);
      double t0 = -1e30, t1 = 1e30;
      for (int k = 0; k < 3; ++k) {
        double a = (-half - o[k]) / d[k], b = (half - o[k]) / d[k];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
      }
      const bool hit = t0 <= t1;
      analytic_pixels += hit;
      if (hit != in_mask(r, u, v)) ++disagree;
      if (hit && interior(r, u, v, 1))
        worst = std::max(worst, std::abs(depth_at(r, u, v) - t0));  // z = t0 since ray z = 1
    }
  }
  EXPECT_GT(analytic_pixels, 10000);
  EXPECT_LE(std::abs(r.pixel_count() - analytic_pixels), 2);
  EXPECT_LE(disagree, 2);  // only samples within rounding of the silhouette
  EXPECT_LT(worst, 0.5e-3);
}

TEST(Renderer, NearPlaneClippingKeepsAFloorThatPassesBehindTheCamera) {
  // A floor 0.1 m below the camera (camera y points down) from 1 m behind to 3 m ahead.
  const io::Mesh m = quad({-1, 0.1, -1}, {1, 0.1, -1}, {1, 0.1, 3}, {-1, 0.1, 3});
  RenderOptions opt;
  opt.znear = 0.05;
  const RenderResult r = Renderer(m).render(Eigen::Matrix4d::Identity(), kK, opt);
  int checked = 0;
  double worst = 0.0;
  for (int v = 241; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d d = ray(u, v);
      const double z = 0.1 / d.y();
      const double x = z * d.x();
      if (z < 0.06 || z > 2.9 || std::abs(x) > 0.95) continue;
      ASSERT_TRUE(in_mask(r, u, v)) << u << "," << v;
      worst = std::max(worst, std::abs(depth_at(r, u, v) - z));
      ++checked;
    }
  }
  EXPECT_GT(checked, 50000);
  EXPECT_LT(worst, 0.5e-3);
  // Nothing is drawn above the horizon or nearer than znear.
  for (float z : r.depth)
    if (z > 0) EXPECT_GE(z, 0.05f * 0.9999f);
  EXPECT_GE(r.y0, 240);
}

TEST(Renderer, GridOfTrianglesWithEdgesThroughPixelCentresHasNoHoles) {
  // 8 x 8 cells of 8 px each, vertices exactly on pixel centres (dyadic coordinates, so
  // exact in float): every sample on a shared edge or vertex must be drawn exactly once,
  // and the tie rule (sample shifted by (eps, eps^2)) owns the left and top borders.
  io::Mesh m;
  const int n = 9;
  m.vertices.resize(n * n, 3);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.vertices.row(j * n + i) << 0.125 + 0.0625 * i, 0.125 + 0.0625 * j, 0.0;
  m.faces.resize(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
      if ((i + j) % 2) {
        m.faces.row(f++) << a, b, c;
        m.faces.row(f++) << a, c, d;
      } else {
        m.faces.row(f++) << a, b, d;
        m.faces.row(f++) << b, c, d;
      }
    }
  const Intrinsics K{128.0, 128.0, 0.0, 0.0, 0.0};
  const RenderResult r = Renderer(m).render(pose(Eigen::Matrix3d::Identity(), {0, 0, 1}), K, RenderOptions{});
  for (int v = 16; v < 80; ++v)
    for (int u = 16; u < 80; ++u) ASSERT_TRUE(in_mask(r, u, v)) << u << "," << v;
  EXPECT_EQ(r.pixel_count(), 64 * 64);
}

TEST(Renderer, ColourIsPerspectiveCorrect) {
  // Red grows linearly along the plane's x; a strongly tilted plane would show an
  // error of several units with affine (screen-space) interpolation.
  io::Mesh m = quad({-0.2, -0.1, 0}, {0.2, -0.1, 0}, {0.2, 0.1, 0}, {-0.2, 0.1, 0});
  m.colors.resize(4, 3);
  m.colors << 0, 0, 0, 250, 0, 0, 250, 0, 0, 0, 0, 0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(0, 0, 0.5);
  RenderOptions opt;
  opt.shade = false;
  const RenderResult r = Renderer(m).render(pose(R, t), kK, opt);
  Eigen::Vector3d n = R.col(2);
  int checked = 0;
  for (int v = r.y0; v < r.y0 + r.height; v += 3) {
    for (int u = r.x0; u < r.x0 + r.width; u += 3) {
      if (!interior(r, u, v, 1)) continue;
      const Eigen::Vector3d d = ray(u, v);
      const Eigen::Vector3d p_obj = R.transpose() * (n.dot(t) / n.dot(d) * d - t);
      const double red = 250.0 * (p_obj.x() + 0.2) / 0.4;
      EXPECT_NEAR(r.color[3 * static_cast<size_t>((v - r.y0) * r.width + (u - r.x0))], red, 1.0);
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

TEST(Renderer, ShadingAndDefaultGrey) {
  const io::Mesh m = quad({-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0});
  const RenderResult r = Renderer(m).render(pose(Eigen::Matrix3d::Identity(), {0, 0, 0.5}), kK, RenderOptions{});
  // At the principal point the ray is the normal: full light.
  const size_t centre = 3 * static_cast<size_t>((240 - r.y0) * r.width + (320 - r.x0));
  EXPECT_NEAR(r.color[centre], render::kDefaultGrey, 1);
  // Tilted 60 degrees: shade = ambient + (1 - ambient) cos(60) (at the centre ray).
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const RenderResult r2 = Renderer(m).render(pose(R, {0, 0, 0.5}), kK, RenderOptions{});
  const double cosine = std::abs(R.col(2).dot(ray(320, 240).normalized()));
  const size_t c2 = 3 * static_cast<size_t>((240 - r2.y0) * r2.width + (320 - r2.x0));
  EXPECT_NEAR(r2.color[c2], render::kDefaultGrey * (render::kAmbient + (1 - render::kAmbient) * cosine), 1.0);
}

TEST(Renderer, InterpolatedVertexNormalsAreUsed) {
  io::Mesh m = quad({-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0});
  m.normals.resize(4, 3);
  m.normals << -1, 0, -1, 1, 0, -1, 1, 0, -1, -1, 0, -1;  // a "cylinder" bent along x
  io::validate_mesh(m);
  const RenderResult r = Renderer(m).render(pose(Eigen::Matrix3d::Identity(), {0, 0, 0.5}), kK, RenderOptions{});
  EXPECT_NEAR((normal_at(r, 320, 240) - Eigen::Vector3f(0.005f, 0, -1).normalized()).norm(), 0.0f, 1e-4f);
  EXPECT_LT(normal_at(r, 230, 240).x(), -0.6f);
  EXPECT_GT(normal_at(r, 410, 240).x(), 0.6f);
  EXPECT_NEAR(normal_at(r, 410, 240).norm(), 1.0f, 1e-5f);
}

TEST(Renderer, BackFaceCullingDropsFacesPointingAway) {
  io::Mesh m = box(0.05);  // outward winding
  RenderOptions opt;
  opt.cull_back = true;
  const Eigen::Matrix4d T =
      pose(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix(), {0, 0, 0.5});
  const RenderResult culled = Renderer(m).render(T, kK, opt);
  const RenderResult all = Renderer(m).render(T, kK, RenderOptions{});
  EXPECT_EQ(culled.pixel_count(), all.pixel_count());
  EXPECT_EQ(culled.depth, all.depth);
  // Inverting the winding turns the near faces into back faces: the far side shows.
  for (int f = 0; f < m.faces.rows(); ++f) std::swap(m.faces(f, 1), m.faces(f, 2));
  const RenderResult inside = Renderer(m).render(T, kK, opt);
  ASSERT_EQ(inside.pixel_count(), all.pixel_count());
  double near_sum = 0, far_sum = 0;
  for (size_t i = 0; i < all.depth.size(); ++i) {
    near_sum += all.depth[i];
    far_sum += inside.depth[i];
  }
  EXPECT_GT((far_sum - near_sum) / static_cast<double>(all.pixel_count()), 0.03);
}

TEST(Renderer, AutoCullOnlyForClosedOutwardMeshes) {
  RenderOptions autocull;
  autocull.auto_cull = true;
  const Eigen::Matrix4d T =
      pose(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix(), {0, 0, 0.4});
  const Renderer closed(box(0.05));
  EXPECT_TRUE(closed.closed_outward());
  EXPECT_EQ(closed.render(T, kK, autocull).depth, closed.render(T, kK, RenderOptions{}).depth);
  // An open quad seen from behind: culling removes it, auto culling must not.
  const Renderer plane(quad({-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}));
  EXPECT_FALSE(plane.closed_outward());
  RenderOptions cull;
  cull.cull_back = true;
  const Eigen::Matrix4d front = pose(Eigen::Matrix3d::Identity(), {0, 0, 0.5});
  EXPECT_GT(plane.render(front, kK, autocull).pixel_count(), 1000);
  EXPECT_EQ(plane.render(front, kK, cull).pixel_count(), 0);  // its normal points away (+z)
  // An inside-out box is closed but not outward: no auto culling either.
  io::Mesh inverted = box(0.05);
  for (int f = 0; f < inverted.faces.rows(); ++f) std::swap(inverted.faces(f, 1), inverted.faces(f, 2));
  EXPECT_FALSE(Renderer(inverted).closed_outward());
}

TEST(Renderer, RenderManyIsDeterministicAndIndependentOfThreads) {
  const io::Mesh m = box(0.05);
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 12; ++i)
    poses.push_back(pose(Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
                         {0.01 * i, 0, 0.4 + 0.02 * i}));
  const Renderer renderer(m);
  const auto one = renderer.render_many(poses, kK, RenderOptions{}, 1);
  const auto two = renderer.render_many(poses, kK, RenderOptions{}, 2);
  ASSERT_EQ(one.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    const RenderResult single = renderer.render(poses[i], kK, RenderOptions{});
    EXPECT_GT(single.pixel_count(), 1000);
    EXPECT_EQ(one[i].depth, two[i].depth);
    EXPECT_EQ(one[i].normals, two[i].normals);
    EXPECT_EQ(one[i].color, two[i].color);
    EXPECT_EQ(one[i].depth, single.depth);
    EXPECT_EQ(one[i].x0, single.x0);
  }
}

TEST(Renderer, OutOfViewAndBehindTheCameraGiveEmptyResults) {
  const Renderer renderer(box(0.05));
  EXPECT_EQ(renderer.render(pose(Eigen::Matrix3d::Identity(), {0, 0, -1}), kK, RenderOptions{}).pixel_count(), 0);
  const RenderResult r = renderer.render(pose(Eigen::Matrix3d::Identity(), {5, 0, 1}), kK, RenderOptions{});
  EXPECT_EQ(r.width, 0);
  EXPECT_TRUE(r.depth.empty());
}

TEST(Renderer, BadInputNamesTheArgument) {
  const Renderer renderer(box(0.05));
  Eigen::Matrix4d bad = Eigen::Matrix4d::Identity();
  bad(0, 0) = 2.0;
  EXPECT_NE(error_of([&] { renderer.render(bad, kK, RenderOptions{}); }).rfind("T_cam_obj:", 0), std::string::npos);
  EXPECT_NE(error_of([&] {
              renderer.render(Eigen::Matrix4d::Identity(), Intrinsics{0, 1, 0, 0, 0}, RenderOptions{});
            }).rfind("K:", 0),
            std::string::npos);
  RenderOptions opt;
  opt.width = 0;
  EXPECT_NE(error_of([&] { renderer.render(Eigen::Matrix4d::Identity(), kK, opt); }).rfind("size:", 0),
            std::string::npos);
  opt = RenderOptions{};
  opt.znear = 0;
  EXPECT_NE(error_of([&] { renderer.render(Eigen::Matrix4d::Identity(), kK, opt); }).rfind("znear:", 0),
            std::string::npos);
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(2, 0) = 1;
  EXPECT_NE(error_of([&] { render::intrinsics_from_matrix(K); }).rfind("K:", 0), std::string::npos);
  io::Mesh m = box(0.05);
  m.faces(0, 0) = 99;
  EXPECT_NE(error_of([&] { Renderer{m}; }).rfind("faces:", 0), std::string::npos);
}

TEST(Intrinsics, ScaledCameraSeesAPointAtTheSamePlaceOfThePicture) {
  // u' = s (u + 1/2) - 1/2: the same fraction of the image's width, with skew.
  const Intrinsics K{500.0, 480.0, 319.5, 239.5, 2.0};
  const Eigen::Vector3d p(0.12, -0.07, 1.3);
  auto project = [&](const Intrinsics& k) {
    return Eigen::Vector2d((k.fx * p.x() + k.skew * p.y()) / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
  };
  for (double s : {1.0, 0.5, 0.25}) {
    const Eigen::Vector2d full = project(K), scaled = project(render::scaled_intrinsics(K, s));
    EXPECT_NEAR(scaled.x(), s * (full.x() + 0.5) - 0.5, 1e-12);
    EXPECT_NEAR(scaled.y(), s * (full.y() + 0.5) - 0.5, 1e-12);
  }
}
