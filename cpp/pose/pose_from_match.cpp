#include "pose/pose_from_match.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry/camera.hpp"
#include "geometry/rigid.hpp"

namespace posemotion::pose {

OriginDepth depth_from_features(const std::vector<double>& scene_depth_mm,
                                const std::vector<double>& template_feature_depth_mm, double template_origin_depth_mm,
                                double tolerance_mm) {
  if (scene_depth_mm.size() != template_feature_depth_mm.size()) {
    throw std::invalid_argument("scene_depth_mm: expected one depth per template feature (" +
                                std::to_string(template_feature_depth_mm.size()) + "), got " +
                                std::to_string(scene_depth_mm.size()));
  }
  if (!(tolerance_mm > 0.0)) throw std::invalid_argument("tolerance_mm: must be positive");
  if (!std::isfinite(template_origin_depth_mm)) {
    throw std::invalid_argument("template_origin_depth_mm: must be finite");
  }
  std::vector<double> origin_estimates;
  origin_estimates.reserve(scene_depth_mm.size());
  for (size_t i = 0; i < scene_depth_mm.size(); ++i) {
    const double zs = scene_depth_mm[i], zt = template_feature_depth_mm[i];
    if (!(zs > 0.0) || !std::isfinite(zs) || !(zt > 0.0) || !std::isfinite(zt)) continue;
    origin_estimates.push_back(zs - (zt - template_origin_depth_mm));  // eq. 3.26, one term
  }
  if (origin_estimates.empty()) {
    throw std::invalid_argument("scene_depth_mm: no feature has a valid depth (all zero or NaN)");
  }
  std::vector<double> sorted = origin_estimates;
  const size_t mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(mid), sorted.end());
  const double median = sorted[mid];
  double sum = 0.0;
  int inliers = 0;
  for (double z : origin_estimates) {
    if (std::abs(z - median) <= tolerance_mm) {
      sum += z;
      ++inliers;
    }
  }
  OriginDepth out;
  out.valid = static_cast<int>(origin_estimates.size());
  out.inliers = inliers;
  out.inlier_fraction = scene_depth_mm.empty() ? 0.0 : static_cast<double>(inliers) / scene_depth_mm.size();
  out.z = 1e-3 * (sum / inliers);
  return out;
}

Eigen::Matrix3d rotation_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (!(a.norm() > 0.0) || !(b.norm() > 0.0)) throw std::invalid_argument("rotation_between: zero direction");
  return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

Eigen::Vector2d origin_pixel_from_match(const TemplateView& view, double x, double y, double roll,
                                        const Eigen::Vector2d& pivot_px) {
  const Eigen::Vector3d t = view.T_cam_obj.topRightCorner<3, 1>();
  if (!(t.z() > 0.0))
    throw std::invalid_argument("T_cam_obj: the template's object origin is not in front of the camera");
  const Eigen::Vector3d uvw = view.K * t;
  const Eigen::Vector2d origin_in_box = uvw.head<2>() / uvw.z() - view.box_origin_px;
  // The image content turns by `roll` about the pivot (y down, atan2(dy, dx) convention).
  const double c = std::cos(roll), s = std::sin(roll);
  const Eigen::Vector2d d = origin_in_box - pivot_px;
  return Eigen::Vector2d(x, y) + pivot_px + Eigen::Vector2d(c * d.x() - s * d.y(), s * d.x() + c * d.y());
}

Eigen::Matrix4d pose_from_match(const TemplateView& view, double x, double y, const Eigen::Matrix3d& K_scene,
                                double roll, const Eigen::Vector2d& pivot_px, double z_origin) {
  geometry::validate_intrinsics(view.K, "template K");
  geometry::validate_intrinsics(K_scene, "K");
  const Eigen::Matrix4d T_t = geometry::validate_rigid(view.T_cam_obj, "T_cam_obj");
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(roll)) {
    throw std::invalid_argument("match: x, y and roll must be finite");
  }
  const Eigen::Vector3d t_t = T_t.topRightCorner<3, 1>();
  const Eigen::Vector2d c_s = origin_pixel_from_match(view, x, y, roll, pivot_px);

  double z = z_origin;
  if (std::isnan(z)) {
    // Same apparent size: distance scales with the focal length (geometric mean of fx, fy).
    const double f_t = std::sqrt(view.K(0, 0) * view.K(1, 1));
    const double f_s = std::sqrt(K_scene(0, 0) * K_scene(1, 1));
    z = t_t.z() * f_s / f_t;
  }
  if (!(z > 0.0) || !std::isfinite(z)) throw std::invalid_argument("z_origin: must be positive (metres) or NaN");

  const Eigen::Vector3d ray_s = K_scene.inverse() * Eigen::Vector3d(c_s.x(), c_s.y(), 1.0);
  const Eigen::Vector3d ray_t = t_t.normalized();
  // Image rotation by +roll (y down) is a camera-frame rotation by +roll about +z; about the
  // template's origin ray in general.
  const Eigen::Matrix3d R_roll = Eigen::AngleAxisd(roll, ray_t).toRotationMatrix();
  const Eigen::Matrix3d R = rotation_between(ray_t, ray_s) * R_roll * T_t.topLeftCorner<3, 3>();

  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = ray_s * (z / ray_s.z());
  return T;
}

}  // namespace posemotion::pose
