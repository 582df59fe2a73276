#include "geometry/camera.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace posemotion::geometry {

void validate_intrinsics(const Eigen::Matrix3d& K, const std::string& name) {
  if (!K.allFinite()) throw std::invalid_argument(name + ": intrinsics contain NaN or infinity");
  if (!(K(0, 0) > 0.0) || !(K(1, 1) > 0.0)) {
    std::ostringstream msg;
    msg << name << ": focal lengths fx = K[0,0] and fy = K[1,1] must be positive, got fx = " << K(0, 0)
        << ", fy = " << K(1, 1);
    throw std::invalid_argument(msg.str());
  }
  if (K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || std::abs(K(2, 2) - 1.0) > 1e-12) {
    std::ostringstream msg;
    msg << name << ": expected [[fx, s, cx], [0, fy, cy], [0, 0, 1]], got [" << K.row(0) << "; " << K.row(1) << "; "
        << K.row(2) << "]";
    throw std::invalid_argument(msg.str());
  }
}

Pixels2 project(const Points3& points, const Eigen::Matrix4d& T_cam_obj, const Eigen::Matrix3d& K) {
  validate_intrinsics(K, "K");
  const Eigen::Matrix3d R = T_cam_obj.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_cam_obj.topRightCorner<3, 1>();
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2), s = K(0, 1);
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Pixels2 uv(points.rows(), 2);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d p = R * points.row(i).transpose() + t;
    if (!(p.z() > 0.0) || !std::isfinite(p.z())) {
      uv.row(i) << kNaN, kNaN;
      continue;
    }
    const double iz = 1.0 / p.z();
    uv.row(i) << fx * p.x() * iz + s * p.y() * iz + cx, fy * p.y() * iz + cy;
  }
  return uv;
}

Points3 backproject(const Pixels2& pixels, const Eigen::VectorXd& z, const Eigen::Matrix3d& K) {
  validate_intrinsics(K, "K");
  if (z.size() != pixels.rows()) {
    throw std::invalid_argument("z: expected one depth per pixel (" + std::to_string(pixels.rows()) + "), got " +
                                std::to_string(z.size()));
  }
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2), s = K(0, 1);
  Points3 P(pixels.rows(), 3);
  for (Eigen::Index i = 0; i < pixels.rows(); ++i) {
    const double yn = (pixels(i, 1) - cy) / fy;
    P.row(i) << (pixels(i, 0) - cx - s * yn) * z(i) / fx, yn * z(i), z(i);
  }
  return P;
}

double rotation_angle(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb) {
  const Eigen::Matrix3d M = Ra.transpose() * Rb;
  // vee of the skew part: |.| = sin(angle); (trace - 1)/2 = cos(angle).
  const Eigen::Vector3d w(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
  return std::atan2(0.5 * w.norm(), 0.5 * (M.trace() - 1.0));
}

}  // namespace posemotion::geometry
