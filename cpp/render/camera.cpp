#include "render/camera.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace posemotion::render {

Intrinsics intrinsics_from_matrix(const Eigen::Matrix3d& K) {
  if (!K.allFinite()) throw std::invalid_argument("K: contains NaN or infinite entries");
  if (K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || std::abs(K(2, 2) - 1.0) > 1e-12) {
    std::ostringstream msg;
    msg << "K: expected [[fx, s, cx], [0, fy, cy], [0, 0, 1]], got [" << K.row(0) << "; " << K.row(1)
        << "; " << K.row(2) << "]";
    throw std::invalid_argument(msg.str());
  }
  if (!(K(0, 0) > 0.0) || !(K(1, 1) > 0.0)) {
    throw std::invalid_argument("K: focal lengths fx and fy must be positive");
  }
  return Intrinsics{K(0, 0), K(1, 1), K(0, 2), K(1, 2), K(0, 1)};
}

}  // namespace posemotion::render
