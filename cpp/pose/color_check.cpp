#include "pose/color_check.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "geometry/parallel_for.hpp"

namespace posemotion::pose {
void hue_saturation(const std::vector<cv::Vec3b>& rgb, std::vector<float>& hue, std::vector<float>& sat) {
  const int n = static_cast<int>(rgb.size());
  hue.resize(rgb.size());
  sat.resize(rgb.size());
  if (n == 0) return;
  cv::Mat f(n, 1, CV_32FC3), hsv;
  for (int i = 0; i < n; ++i) f.at<cv::Vec3f>(i) = cv::Vec3f(rgb[static_cast<size_t>(i)]);
  cv::cvtColor(f, hsv, cv::COLOR_RGB2HSV);
  for (int i = 0; i < n; ++i) {
    const cv::Vec3f& v = hsv.at<cv::Vec3f>(i);
    hue[static_cast<size_t>(i)] = v[0] >= 360.0f ? v[0] - 360.0f : v[0];
    sat[static_cast<size_t>(i)] = v[1];
  }
}

void validate_color_check(const ColorCheckOptions& o) {
  if (o.samples < 1) throw std::invalid_argument("samples: expected at least 1, got " + std::to_string(o.samples));
  if (!(o.grey_saturation > 0.0 && o.grey_saturation <= 1.0))
    throw std::invalid_argument("grey_saturation: expected a saturation in (0, 1], got " +
                                std::to_string(o.grey_saturation));
  if (!(o.resolution > 0.0 && o.resolution <= 1.0))
    throw std::invalid_argument("resolution: expected a render scale in (0, 1], got " + std::to_string(o.resolution));
  if (!(o.hue_tolerance_deg > 0.0 && o.hue_tolerance_deg <= 180.0))
    throw std::invalid_argument("hue_tolerance_deg: expected an angle in (0, 180] degrees, got " +
                                std::to_string(o.hue_tolerance_deg));
}

double color_agreement(const std::vector<cv::Vec3b>& scene, const std::vector<cv::Vec3b>& model,
                       const ColorCheckOptions& o) {
  if (scene.size() != model.size())
    throw std::invalid_argument("model: expected one colour per scene colour (" + std::to_string(scene.size()) +
                                "), got " + std::to_string(model.size()));
  if (scene.empty()) return 0.0;
  std::vector<float> hs, ss, hm, sm;
  hue_saturation(scene, hs, ss);
  hue_saturation(model, hm, sm);
  size_t agree = 0;
  for (size_t i = 0; i < scene.size(); ++i) agree += colors_agree(hs[i], ss[i], hm[i], sm[i], o);
  return static_cast<double>(agree) / static_cast<double>(scene.size());
}

render::RenderOptions color_render_options(int width, int height) {
  render::RenderOptions ro;
  ro.width = width;
  ro.height = height;
  ro.auto_cull = true;
  ro.normals = false;
  ro.color = true;
  return ro;
}

std::vector<int> spread_silhouette(const render::RenderResult& r, int samples) {
  std::vector<int> silhouette;
  for (size_t i = 0; i < r.mask.size(); ++i)
    if (r.mask[i]) silhouette.push_back(static_cast<int>(i));
  const size_t n = silhouette.size(), m = std::min<size_t>(n, static_cast<size_t>(std::max(samples, 0)));
  std::vector<int> out(m);
  for (size_t j = 0; j < m; ++j) out[j] = silhouette[m == 1 ? 0 : j * (n - 1) / (m - 1)];
  return out;
}

std::vector<double> color_agreements(const render::Renderer& renderer, const std::vector<Eigen::Matrix4d>& T_cam_obj,
                                     const render::Intrinsics& K, const cv::Mat& scene_rgb,
                                     const ColorCheckOptions& options, int threads) {
  validate_color_check(options);
  if (scene_rgb.type() != CV_8UC3 || scene_rgb.empty())
    throw std::invalid_argument("color: expected an HxWx3 uint8 RGB image");
  const double s = options.resolution;
  const render::Intrinsics Ks = render::scaled_intrinsics(K, s);
  const render::RenderOptions ro = color_render_options(std::max(1, static_cast<int>(std::ceil(s * scene_rgb.cols))),
                                                        std::max(1, static_cast<int>(std::ceil(s * scene_rgb.rows))));
  auto scene_x = [&](int x) { return std::min(scene_rgb.cols - 1, static_cast<int>(std::floor((x + 0.5) / s))); };
  auto scene_y = [&](int y) { return std::min(scene_rgb.rows - 1, static_cast<int>(std::floor((y + 0.5) / s))); };
  render::validate_options(ro);
  render::validate_intrinsics(Ks);
  std::vector<double> out(T_cam_obj.size(), 0.0);
  geometry::parallel_for_index(T_cam_obj.size(), geometry::resolve_thread_count(threads, T_cam_obj.size()),
                               [&](size_t k) {
                                 const render::RenderResult r = renderer.render(T_cam_obj[k], Ks, ro);
                                 const std::vector<int> picked = spread_silhouette(r, options.samples);
                                 if (picked.empty()) return;
                                 std::vector<cv::Vec3b> scene(picked.size()), model(picked.size());
                                 for (size_t j = 0; j < picked.size(); ++j) {
                                   const int p = picked[j];
                                   const int x = p % r.width, y = p / r.width;
                                   const uint8_t* c = &r.color[3 * static_cast<size_t>(p)];
                                   model[j] = cv::Vec3b(c[0], c[1], c[2]);
                                   scene[j] = scene_rgb.at<cv::Vec3b>(scene_y(y + r.y0), scene_x(x + r.x0));
                                 }
                                 out[k] = color_agreement(scene, model, options);
                               });
  return out;
}

}  // namespace posemotion::pose
