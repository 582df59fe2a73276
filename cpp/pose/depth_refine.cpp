#include "pose/depth_refine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/camera.hpp"
#include "geometry/parallel_for.hpp"
#include "geometry/rigid.hpp"
#include "icp/icp.hpp"

namespace posemotion::pose {
namespace {

// Scene depth in metres at (x, y) of the image; 0 where the sensor has none.
double scene_z(const cv::Mat& depth, int x, int y) { return depth.at<uint16_t>(y, x) * 1e-3; }

// The median as numpy takes it: the mean of the two middle values of an even count.
double median(std::vector<double> v) {
  const size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  const double upper = v[k];
  if (v.size() % 2) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k));
  return 0.5 * (lower + upper);
}

// The renders of steps 1-3: depth and mask only, back faces culled when the mesh allows.
render::RenderOptions depth_only(int width, int height) {
  render::RenderOptions o;
  o.width = width;
  o.height = height;
  o.auto_cull = true;
  o.normals = false;
  o.color = false;
  return o;
}

// Step 1: T moved along its viewing ray onto the measured surface.
Eigen::Matrix4d ray_shift(const render::Renderer& check, Eigen::Matrix4d T, const render::Intrinsics& K,
                          const cv::Mat& depth, const DepthRefineOptions& o) {
  const render::RenderOptions ro = depth_only(depth.cols, depth.rows);
  std::vector<double> d, near;
  for (int it = 0; it < o.ray_shift_iterations; ++it) {
    const render::RenderResult r = check.render(T, K, ro);
    d.clear();
    for (int y = 0; y < r.height; ++y)
      for (int x = 0; x < r.width; ++x) {
        const size_t i = static_cast<size_t>(y) * static_cast<size_t>(r.width) + static_cast<size_t>(x);
        if (!r.mask[i]) continue;
        const double zs = scene_z(depth, x + r.x0, y + r.y0);
        if (zs > 0.0) d.push_back(zs - static_cast<double>(r.depth[i]));
      }
    if (d.size() < 10) break;
    const double m = median(d);
    near.clear();
    for (double v : d)
      if (std::abs(v - m) <= o.tolerance) near.push_back(v);
    const double shift = near.empty() ? 0.0 : median(near);
    if (std::abs(shift) > o.max_ray_shift) break;  // the median lies on something else
    T.topRightCorner<3, 1>() *= (T(2, 3) + shift) / T(2, 3);
  }
  return T;
}

double agreement_at(const render::Renderer& check, const Eigen::Matrix4d& T, const render::Intrinsics& K,
                    const cv::Mat& depth, const DepthRefineOptions& o) {
  return depth_share(check.render(T, K, depth_only(depth.cols, depth.rows)), depth, o.tolerance, o.min_visible_share);
}

DepthRefinement refine_one(const render::Renderer& check, const render::Renderer& model, const Eigen::Matrix4d& T0,
                           const render::Intrinsics& K_render, const Eigen::Matrix3d& K, const cv::Mat& depth,
                           const DepthRefineOptions& o) {
  DepthRefinement out;
  const Eigen::Matrix4d T1 = ray_shift(check, T0, K_render, depth, o);
  out.T_cam_obj = T1;
  out.depth_fraction =
      o.compare_agreement ? agreement_at(check, T1, K_render, depth, o) : std::numeric_limits<double>::quiet_NaN();
  const icp::Points source =
      visible_model_points(model, T1, K, depth.cols, depth.rows, depth, o.tolerance, o.model_points);
  if (source.rows() < 10) return out;
  icp::IcpOptions io;
  io.method = icp::IcpMethod::kPointToPlane;
  io.max_iterations = o.max_iterations;
  io.max_distance = o.gate;
  io.num_threads = 1;  // the hypotheses are spread over the threads instead
  icp::IcpResult res;
  try {
    res = icp::icp_projective_passes(source, depth, K, 1e-3, T1, io, o.gate_schedule, o.window);
  } catch (const std::invalid_argument&) {
    return out;  // no pose from ICP: the shifted pose stands
  }
  out.icp_ran = true;
  out.icp_rmse = res.rmse;
  out.icp_fitness = res.fitness;
  const Eigen::Matrix4d& T = res.T_target_source;
  const double turn = geometry::rotation_angle(T.topLeftCorner<3, 3>(), T1.topLeftCorner<3, 3>());
  if (turn > o.max_turn_rad) return out;
  const double fraction =
      o.compare_agreement ? agreement_at(check, T, K_render, depth, o) : std::numeric_limits<double>::quiet_NaN();
  if (!o.compare_agreement || fraction >= out.depth_fraction) {
    out.T_cam_obj = T;
    out.depth_fraction = fraction;
    out.icp_accepted = true;
  }
  return out;
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

icp::Points visible_model_points(const render::Renderer& model, const Eigen::Matrix4d& T_cam_obj,
                                 const Eigen::Matrix3d& K, int width, int height, const cv::Mat& scene_depth,
                                 double tolerance, int max_points) {
  if (!scene_depth.empty() &&
      (scene_depth.type() != CV_16UC1 || scene_depth.cols != width || scene_depth.rows != height))
    throw std::invalid_argument("depth: expected an HxW uint16 image (millimetres) of the image size");
  if (max_points < 1) throw std::invalid_argument("max_points: expected at least 1, got " + std::to_string(max_points));
  const render::RenderResult r = model.render(T_cam_obj, render::intrinsics_from_matrix(K), depth_only(width, height));
  std::vector<double> u, v, z;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const size_t i = static_cast<size_t>(y) * static_cast<size_t>(r.width) + static_cast<size_t>(x);
      if (!r.mask[i]) continue;
      const double zm = static_cast<double>(r.depth[i]);
      if (!scene_depth.empty()) {
        const double zs = scene_z(scene_depth, x + r.x0, y + r.y0);
        if (zs > 0.0 && zs < zm - tolerance) continue;  // occluded
      }
      u.push_back(x + r.x0);
      v.push_back(y + r.y0);
      z.push_back(zm);
    }
  const size_t n = u.size();
  if (n == 0) return icp::Points(0, 3);
  // evenly spread over the pixels' row-major order: index floor(k (n - 1) / (m - 1)), the last n - 1
  const size_t m = std::min(n, static_cast<size_t>(max_points));
  geometry::Pixels2 px(static_cast<Eigen::Index>(m), 2);
  Eigen::VectorXd zk(static_cast<Eigen::Index>(m));
  const double step = m > 1 ? static_cast<double>(n - 1) / static_cast<double>(m - 1) : 0.0;
  for (size_t k = 0; k < m; ++k) {
    const size_t j = m == n ? k : (k + 1 == m ? n - 1 : static_cast<size_t>(static_cast<double>(k) * step));
    px(static_cast<Eigen::Index>(k), 0) = u[j];
    px(static_cast<Eigen::Index>(k), 1) = v[j];
    zk(static_cast<Eigen::Index>(k)) = z[j];
  }
  const geometry::Points3 P = geometry::backproject(px, zk, K);
  const Eigen::Matrix4d T_obj_cam = geometry::rigid_inverse(T_cam_obj);
  icp::Points out(P.rows(), 3);
  for (Eigen::Index k = 0; k < P.rows(); ++k)
    out.row(k) =
        (T_obj_cam.topLeftCorner<3, 3>() * P.row(k).transpose() + T_obj_cam.topRightCorner<3, 1>()).transpose();
  return out;
}

void validate_depth_refine(const DepthRefineOptions& o) {
  if (!positive(o.tolerance))
    throw std::invalid_argument("tolerance: expected a positive distance in metres, got " +
                                std::to_string(o.tolerance));
  if (!positive(o.gate))
    throw std::invalid_argument("gate: expected a positive distance in metres, got " + std::to_string(o.gate));
  if (o.gate_schedule.empty()) throw std::invalid_argument("gate_schedule: expected at least one pass");
  for (double f : o.gate_schedule)
    if (!positive(f))
      throw std::invalid_argument("gate_schedule: expected positive finite fractions of the gate, got " +
                                  std::to_string(f));
  if (o.model_points < 10)
    throw std::invalid_argument("model_points: expected at least 10, got " + std::to_string(o.model_points));
  if (o.window < 0 || o.window > 10)
    throw std::invalid_argument("window: expected 0 to 10 pixels, got " + std::to_string(o.window));
  if (o.max_iterations < 1)
    throw std::invalid_argument("max_iterations: expected at least 1, got " + std::to_string(o.max_iterations));
  if (!positive(o.max_turn_rad))
    throw std::invalid_argument("max_turn_rad: expected a positive angle in radians, got " +
                                std::to_string(o.max_turn_rad));
  if (o.ray_shift_iterations < 0)
    throw std::invalid_argument("ray_shift_iterations: expected at least 0, got " +
                                std::to_string(o.ray_shift_iterations));
  if (!(o.max_ray_shift > 0.0))  // NaN fails too
    throw std::invalid_argument("max_ray_shift: expected a positive distance in metres, got " +
                                std::to_string(o.max_ray_shift));
  if (!(o.min_visible_share >= 0.0 && o.min_visible_share <= 1.0))
    throw std::invalid_argument("min_visible_share: expected a share in [0, 1], got " +
                                std::to_string(o.min_visible_share));
}

double depth_share(const render::RenderResult& r, const cv::Mat& scene_depth, double tolerance,
                   double min_visible_share) {
  size_t n = 0, seen = 0, agree = 0;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const size_t i = static_cast<size_t>(y) * static_cast<size_t>(r.width) + static_cast<size_t>(x);
      if (!r.mask[i]) continue;
      ++n;
      const double zs = scene_z(scene_depth, x + r.x0, y + r.y0);
      const double res = zs - static_cast<double>(r.depth[i]);
      if (zs > 0.0 && std::abs(res) <= 0.5 * tolerance) ++agree;
      if (!(zs > 0.0 && res < -tolerance)) ++seen;
    }
  if (n == 0) return 0.0;
  return static_cast<double>(agree) / std::max(static_cast<double>(seen), min_visible_share * static_cast<double>(n));
}

std::vector<DepthRefinement> refine_depth(const render::Renderer& check, const render::Renderer& model,
                                          const std::vector<Eigen::Matrix4d>& T_cam_obj, const Eigen::Matrix3d& K,
                                          const cv::Mat& scene_depth, const DepthRefineOptions& options, int threads) {
  validate_depth_refine(options);
  if (scene_depth.empty() || scene_depth.type() != CV_16UC1)
    throw std::invalid_argument("depth: expected a non-empty HxW uint16 image (millimetres)");
  const render::Intrinsics K_render = render::intrinsics_from_matrix(K);
  for (size_t i = 0; i < T_cam_obj.size(); ++i)
    if (!T_cam_obj[i].allFinite())
      throw std::invalid_argument("T_cam_obj[" + std::to_string(i) + "]: expected a finite 4x4 pose");
  std::vector<DepthRefinement> out(T_cam_obj.size());
  geometry::parallel_for_index(
      T_cam_obj.size(), geometry::resolve_thread_count(threads, T_cam_obj.size()),
      [&](size_t i) { out[i] = refine_one(check, model, T_cam_obj[i], K_render, K, scene_depth, options); });
  return out;
}

}  // namespace posemotion::pose
