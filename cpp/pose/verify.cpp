#include "pose/verify.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/morphology.hpp"
#include "geometry/parallel_for.hpp"
#include "pose/gradient_angles.hpp"

namespace posemotion::pose {
namespace {

// Scene depth in metres at (x, y); 0 outside the image or where the sensor has none.
double scene_z(const cv::Mat& depth, int x, int y) {
  if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) return 0.0;
  return depth.at<uint16_t>(y, x) * 1e-3;
}

// |cos(theta - a)| of the render's orientation theta against the scene's a, from the scene's
// doubled-angle vector: cos^2(theta - a) = (1 + cos 2theta cos 2a + sin 2theta sin 2a) / 2.
// NaN where the scene has no orientation or the pixel is outside.
double alignment(const cv::Mat& doubled, int x, int y, double theta) {
  if (x < 0 || y < 0 || x >= doubled.cols || y >= doubled.rows) return std::numeric_limits<double>::quiet_NaN();
  const cv::Vec2f d = doubled.at<cv::Vec2f>(y, x);
  const double c2 = 0.5 * (1.0 + std::cos(2.0 * theta) * d[0] + std::sin(2.0 * theta) * d[1]);
  return std::sqrt(std::clamp(c2, 0.0, 1.0));  // NaN stays NaN
}

double share(double part, double whole_seen, double all, double min_share) {
  return part / std::max(whole_seen, min_share * all);
}

// Depth, visibility and colour over the silhouette.
void silhouette_pixels(const render::RenderResult& r, const cv::Mat& rgb, const cv::Mat& depth, const VerifyOptions& o,
                       Agreement& a) {
  const double tol = o.tolerance;
  size_t n = 0, seen = 0, agree = 0;
  std::vector<cv::Vec3b> scene, model;
  for (int y = 0; y < r.height; ++y) {
    for (int x = 0; x < r.width; ++x) {
      const size_t i = static_cast<size_t>(y) * static_cast<size_t>(r.width) + static_cast<size_t>(x);
      if (!r.mask[i]) continue;
      ++n;
      const double zs = scene_z(depth, x + r.x0, y + r.y0);
      const double res = zs - static_cast<double>(r.depth[i]);
      if (zs > 0.0 && std::abs(res) <= 0.5 * tol) ++agree;
      if (zs > 0.0 && res < -tol) continue;  // occluded: something lies in front of the model
      ++seen;
      if (o.color) {
        scene.push_back(rgb.at<cv::Vec3b>(y + r.y0, x + r.x0));
        model.emplace_back(r.color[3 * i], r.color[3 * i + 1], r.color[3 * i + 2]);
      }
    }
  }
  if (n == 0) return;
  a.depth = share(static_cast<double>(agree), static_cast<double>(seen), static_cast<double>(n), o.min_visible_share);
  a.visible = static_cast<double>(seen) / static_cast<double>(n);
  if (o.color) {
    const ColorCheckOptions c{1, o.grey_saturation, o.hue_tolerance_deg, 1.0};
    a.color = color_agreement(scene, model, c);
  }
}

// Edge agreement at the render's edge pixels: the silhouette and the 4-neighbour ring just
// outside it with a render gradient of at least render_edge_magnitude, on the crop padded by
// crop_pad background pixels (so the silhouette's own gradient is seen).
double edge_agreement(const render::RenderResult& r, const cv::Mat& depth, const cv::Mat& doubled,
                      const VerifyOptions& o) {
  const int pad = o.crop_pad, wp = r.width + 2 * pad, hp = r.height + 2 * pad;
  cv::Mat image(hp, wp, CV_8UC3, cv::Scalar::all(0));
  std::vector<uint8_t> inside(static_cast<size_t>(wp) * static_cast<size_t>(hp), 0);
  std::vector<double> z(inside.size(), 0.0);
  for (int y = 0; y < r.height; ++y) {
    for (int x = 0; x < r.width; ++x) {
      const size_t i = static_cast<size_t>(y) * static_cast<size_t>(r.width) + static_cast<size_t>(x);
      image.at<cv::Vec3b>(y + pad, x + pad) = cv::Vec3b(r.color[3 * i], r.color[3 * i + 1], r.color[3 * i + 2]);
      if (!r.mask[i]) continue;
      const size_t j = static_cast<size_t>(y + pad) * static_cast<size_t>(wp) + static_cast<size_t>(x + pad);
      inside[j] = 1;
      z[j] = r.depth[i];
    }
  }
  std::vector<cv::Point> pixels;
  std::vector<double> z_edge;
  for (int y = 1; y + 1 < hp; ++y) {
    for (int x = 1; x + 1 < wp; ++x) {
      const size_t j = static_cast<size_t>(y) * static_cast<size_t>(wp) + static_cast<size_t>(x);
      const size_t nb[4] = {j - 1, j + 1, j - static_cast<size_t>(wp), j + static_cast<size_t>(wp)};
      double z_near = 0.0;
      bool near = inside[j] != 0;
      for (size_t k : nb) {
        near = near || inside[k] != 0;
        z_near = std::max(z_near, z[k]);
      }
      if (!near) continue;
      pixels.emplace_back(x, y);
      // a ring pixel takes the largest depth among its neighbours: the object's side of the edge
      z_edge.push_back(z[j] > 0.0 ? z[j] : std::max(z[j], z_near));
    }
  }
  const std::vector<double> theta = gradient_angles_at(image, pixels, o.render_edge_magnitude);
  size_t total = 0, seen = 0;
  double sum = 0.0;
  for (size_t k = 0; k < pixels.size(); ++k) {
    if (!std::isfinite(theta[k])) continue;
    ++total;
    const int x = pixels[k].x + r.x0 - pad, y = pixels[k].y + r.y0 - pad;
    const double zs = scene_z(depth, x, y);
    if (zs > 0.0 && zs < z_edge[k] - o.tolerance) continue;  // occluded edge pixel
    ++seen;
    const double c = alignment(doubled, x, y, theta[k]);
    if (std::isfinite(c)) sum += c;
  }
  if (total == 0) return 0.0;
  return share(sum, static_cast<double>(seen), static_cast<double>(total), o.min_visible_share);
}

// Silhouette agreement at the ring ring_inner < d <= ring_outer (chessboard pixels) outside
// the silhouette, against the largest model depth within ring_outer.
double silhouette_agreement(const render::RenderResult& r, const cv::Mat& depth, const VerifyOptions& o) {
  const int p = o.ring_outer + 1, wq = r.width + 2 * p, hq = r.height + 2 * p;
  cv::Mat mask(hq, wq, CV_8UC1, cv::Scalar::all(0));
  cv::Mat z_model(hq, wq, CV_64FC1, cv::Scalar::all(0.0));
  for (int y = 0; y < r.height; ++y) {
    for (int x = 0; x < r.width; ++x) {
      const size_t i = static_cast<size_t>(y) * static_cast<size_t>(r.width) + static_cast<size_t>(x);
      if (!r.mask[i]) continue;
      mask.at<uint8_t>(y + p, x + p) = 1;
      z_model.at<double>(y + p, x + p) = r.depth[i];
    }
  }
  cv::Mat outer, inner, z_max;
  geometry::dilate_mask(mask, o.ring_outer, outer);
  geometry::dilate_mask(mask, o.ring_inner, inner);
  geometry::max_filter(z_model, o.ring_outer, z_max);  // outside pixels take no part
  size_t ring = 0, support = 0, contradiction = 0;
  for (int y = 0; y < hq; ++y) {
    for (int x = 0; x < wq; ++x) {
      if (!outer.at<uint8_t>(y, x) || inner.at<uint8_t>(y, x)) continue;
      ++ring;
      const double zs = scene_z(depth, x - p + r.x0, y - p + r.y0);
      if (zs <= 0.0) continue;  // no depth: unknown
      const double zm = z_max.at<double>(y, x);
      if (zs > zm + o.tolerance) {
        ++support;  // the scene lies beyond the model: the object stands out
      } else if (std::abs(zs - zm) <= o.tolerance) {
        ++contradiction;  // the scene continues the model's surface
      }
      // else an occluder in front: left out
    }
  }
  const double ns = static_cast<double>(support);
  return ns / std::max({ns + static_cast<double>(contradiction), o.min_visible_share * static_cast<double>(ring), 1.0});
}

void check_scene(const cv::Mat& rgb, const cv::Mat& depth, const cv::Mat& doubled) {
  if (rgb.empty() || rgb.type() != CV_8UC3) throw std::invalid_argument("color: expected an HxWx3 uint8 RGB image");
  if (depth.type() != CV_16UC1 || depth.size() != rgb.size())
    throw std::invalid_argument("depth: expected an HxW uint16 image (mm) of the colour image's size");
  if (doubled.type() != CV_32FC2 || doubled.size() != rgb.size())
    throw std::invalid_argument("doubled: expected an HxWx2 float32 doubled-angle image of the colour image's size");
}

}  // namespace

void validate_verify(const VerifyOptions& o) {
  if (!(std::isfinite(o.tolerance) && o.tolerance > 0.0))
    throw std::invalid_argument("tolerance: expected a positive distance in metres, got " +
                                std::to_string(o.tolerance));
  if (!(o.min_visible_share >= 0.0 && o.min_visible_share <= 1.0))
    throw std::invalid_argument("min_visible_share: expected a share in [0, 1], got " +
                                std::to_string(o.min_visible_share));
  if (!(std::isfinite(o.render_edge_magnitude) && o.render_edge_magnitude >= 0.0))
    throw std::invalid_argument("render_edge_magnitude: expected a magnitude >= 0, got " +
                                std::to_string(o.render_edge_magnitude));
  if (o.crop_pad < 1)
    throw std::invalid_argument("crop_pad: expected at least 1 pixel, got " + std::to_string(o.crop_pad));
  if (!(o.ring_inner > 0 && o.ring_inner < o.ring_outer))
    throw std::invalid_argument("ring: expected 0 < inner < outer pixels, got " + std::to_string(o.ring_inner) + ", " +
                                std::to_string(o.ring_outer));
  validate_color_check(ColorCheckOptions{1, o.grey_saturation, o.hue_tolerance_deg, 1.0});
}

Agreement verify_render(const render::RenderResult& r, const cv::Mat& scene_rgb, const cv::Mat& scene_depth,
                        const cv::Mat& doubled, const VerifyOptions& o) {
  validate_verify(o);
  check_scene(scene_rgb, scene_depth, doubled);
  Agreement a;
  if (r.width == 0 || r.height == 0) return a;
  if (!o.color) a.color = std::numeric_limits<double>::quiet_NaN();
  silhouette_pixels(r, scene_rgb, scene_depth, o, a);
  a.edges = edge_agreement(r, scene_depth, doubled, o);
  a.silhouette = silhouette_agreement(r, scene_depth, o);
  return a;
}

std::vector<Agreement> verify_agreements(const render::Renderer& renderer,
                                         const std::vector<Eigen::Matrix4d>& T_cam_obj, const render::Intrinsics& K,
                                         const cv::Mat& scene_rgb, const cv::Mat& scene_depth, const cv::Mat& doubled,
                                         const VerifyOptions& options, int threads) {
  validate_verify(options);
  check_scene(scene_rgb, scene_depth, doubled);
  render::RenderOptions ro;
  ro.width = scene_rgb.cols;
  ro.height = scene_rgb.rows;
  ro.auto_cull = true;
  ro.normals = false;
  ro.color = true;
  render::validate_options(ro);
  render::validate_intrinsics(K);
  std::vector<Agreement> out(T_cam_obj.size());
  geometry::parallel_for_index(T_cam_obj.size(), geometry::resolve_thread_count(threads, T_cam_obj.size()),
                               [&](size_t k) {
                                 const render::RenderResult r = renderer.render(T_cam_obj[k], K, ro);
                                 out[k] = verify_render(r, scene_rgb, scene_depth, doubled, options);
                               });
  return out;
}

}  // namespace posemotion::pose
