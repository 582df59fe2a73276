#include "pose/color_samples.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry/parallel_for.hpp"

namespace posemotion::pose {

ColorSamples sample_surface_colors(const render::Renderer& renderer, const Eigen::Matrix4d& T_cam_obj,
                                   const render::Intrinsics& K, int width, int height, int samples) {
  const render::RenderResult r = renderer.render(T_cam_obj, K, color_render_options(width, height));
  const std::vector<int> picked = spread_silhouette(r, samples);  // as the render-based check
  ColorSamples out;
  if (picked.empty()) return out;
  const Eigen::Matrix3d R_obj_cam = T_cam_obj.topLeftCorner<3, 3>().transpose();
  const Eigen::Vector3d t = T_cam_obj.topRightCorner<3, 1>();
  std::vector<cv::Vec3b> rgb(picked.size());
  out.points_obj.resize(picked.size());
  for (size_t j = 0; j < picked.size(); ++j) {
    const int p = picked[j];
    const double u = p % r.width + r.x0, v = p / r.width + r.y0, z = r.depth[static_cast<size_t>(p)];
    // the pixel centre's ray at the rendered depth (camera.hpp's projection inverted)
    const double y = z * (v - K.cy) / K.fy;
    const double x = (z * (u - K.cx) - K.skew * y) / K.fx;
    out.points_obj[j] = R_obj_cam * (Eigen::Vector3d(x, y, z) - t);
    const uint8_t* c = &r.color[3 * static_cast<size_t>(p)];
    rgb[j] = cv::Vec3b(c[0], c[1], c[2]);
  }
  hue_saturation(rgb, out.hue, out.saturation);
  return out;
}

double sampled_color_agreement(const ColorSamples& samples, const Eigen::Matrix4d& T_cam_obj,
                               const render::Intrinsics& K, const cv::Mat& scene_rgb,
                               const ColorCheckOptions& options) {
  const Eigen::Matrix3d R = T_cam_obj.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_cam_obj.topRightCorner<3, 1>();
  std::vector<cv::Vec3b> scene;
  std::vector<size_t> which;
  scene.reserve(samples.points_obj.size());
  which.reserve(samples.points_obj.size());
  for (size_t j = 0; j < samples.points_obj.size(); ++j) {
    const Eigen::Vector3d p = R * samples.points_obj[j] + t;
    if (!(p.z() > 0.0)) continue;
    const double u = (K.fx * p.x() + K.skew * p.y()) / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
    // the pixel whose square [col - 1/2, col + 1/2) holds the projection (camera.hpp)
    const double col = std::floor(u + 0.5), row = std::floor(v + 0.5);
    if (!(col >= 0.0 && row >= 0.0 && col < scene_rgb.cols && row < scene_rgb.rows)) continue;
    scene.push_back(scene_rgb.at<cv::Vec3b>(static_cast<int>(row), static_cast<int>(col)));
    which.push_back(j);
  }
  if (scene.empty()) return 0.0;
  std::vector<float> hue, saturation;
  hue_saturation(scene, hue, saturation);
  size_t agree = 0;
  for (size_t i = 0; i < scene.size(); ++i)
    agree += colors_agree(hue[i], saturation[i], samples.hue[which[i]], samples.saturation[which[i]], options);
  return static_cast<double>(agree) / static_cast<double>(scene.size());
}

ColorSampleBank::ColorSampleBank(const render::Renderer& renderer, const ColorCheckOptions& options)
    : renderer_(renderer), options_(options) {
  validate_color_check(options_);
}

size_t ColorSampleBank::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return held_.size();
}

std::vector<double> ColorSampleBank::agreements(const std::vector<int64_t>& template_ids,
                                                const std::vector<Eigen::Matrix4d>& T_train,
                                                const std::vector<render::Intrinsics>& K_train,
                                                const std::vector<Eigen::Matrix4d>& T_cam_obj,
                                                const render::Intrinsics& K, const cv::Mat& scene_rgb, int threads) {
  const size_t n = template_ids.size();
  if (T_train.size() != n || K_train.size() != n || T_cam_obj.size() != n)
    throw std::invalid_argument("template_ids, T_train, K_train, T_cam_obj: expected one of each per hypothesis, got " +
                                std::to_string(n) + ", " + std::to_string(T_train.size()) + ", " +
                                std::to_string(K_train.size()) + " and " + std::to_string(T_cam_obj.size()));
  if (scene_rgb.type() != CV_8UC3 || scene_rgb.empty())
    throw std::invalid_argument("color: expected an HxWx3 uint8 RGB image");
  render::validate_intrinsics(K);
  for (const render::Intrinsics& k : K_train) render::validate_intrinsics(k);
  auto require_finite = [](const std::vector<Eigen::Matrix4d>& poses, const char* name) {
    for (size_t k = 0; k < poses.size(); ++k)
      if (!poses[k].allFinite())
        throw std::invalid_argument(std::string(name) + ": pose " + std::to_string(k) + " has NaN or infinite entries");
  };
  require_finite(T_train, "T_train");
  require_finite(T_cam_obj, "T_cam_obj");

  // 1. the sets not yet held, each once (the first hypothesis that names it gives its pose)
  std::vector<size_t> missing;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::unordered_map<int64_t, size_t> first;
    for (size_t k = 0; k < n; ++k)
      if (!held_.count(template_ids[k]) && first.emplace(template_ids[k], k).second) missing.push_back(k);
  }
  std::vector<ColorSamples> taken(missing.size());
  geometry::parallel_for_index(missing.size(), geometry::resolve_thread_count(threads, missing.size()), [&](size_t i) {
    const size_t k = missing[i];
    // The training camera at options.resolution: the samples are exact surface points
    // whatever the scale, and 200 of them need fewer pixels than a full-resolution
    // silhouette has (a smaller scale costs less to take).
    const render::Intrinsics ks = render::scaled_intrinsics(K_train[k], options_.resolution);
    const int width = std::max(1, static_cast<int>(std::ceil(2.0 * (ks.cx + 0.5)))),
              height = std::max(1, static_cast<int>(std::ceil(2.0 * (ks.cy + 0.5))));
    taken[i] = sample_surface_colors(renderer_, T_train[k], ks, width, height, options_.samples);
  });
  // 2. every hypothesis against its set's samples
  std::vector<const ColorSamples*> of(n, nullptr);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (size_t i = 0; i < missing.size(); ++i) held_.emplace(template_ids[missing[i]], std::move(taken[i]));
    for (size_t k = 0; k < n; ++k) of[k] = &held_.at(template_ids[k]);
  }
  std::vector<double> out(n, 0.0);
  geometry::parallel_for_index(n, geometry::resolve_thread_count(threads, n), [&](size_t k) {
    out[k] = sampled_color_agreement(*of[k], T_cam_obj[k], K, scene_rgb, options_);
  });
  return out;
}

}  // namespace posemotion::pose
