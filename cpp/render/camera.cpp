#include "render/camera.hpp"

#include "geometry/camera.hpp"

namespace posemotion::render {

Intrinsics intrinsics_from_matrix(const Eigen::Matrix3d& K) {
  geometry::validate_intrinsics(K, "K");
  return Intrinsics{K(0, 0), K(1, 1), K(0, 2), K(1, 2), K(0, 1)};
}

}  // namespace posemotion::render
