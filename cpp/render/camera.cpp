#include "render/camera.hpp"

#include "geometry/camera.hpp"

namespace posemotion::render {

Intrinsics intrinsics_from_matrix(const Eigen::Matrix3d& K) {
  geometry::validate_intrinsics(K, "K");
  return Intrinsics{K(0, 0), K(1, 1), K(0, 2), K(1, 2), K(0, 1)};
}

Intrinsics scaled_intrinsics(const Intrinsics& K, double scale) {
  return Intrinsics{scale * K.fx, scale * K.fy, scale * (K.cx + 0.5) - 0.5, scale * (K.cy + 0.5) - 0.5, scale * K.skew};
}

}  // namespace posemotion::render
