#include "icp/point_types.hpp"

#include <cmath>
#include <stdexcept>

namespace posemotion::icp {

void require_finite(const Points& points, const std::string& name) {
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    if (!points.row(i).allFinite()) {
      throw std::invalid_argument(name + ": point " + std::to_string(i) +
                                  " is not finite (NaN or inf); drop invalid points first");
    }
  }
}

void require_normals(const Points& normals, Eigen::Index num_points, const std::string& name, bool allow_nan) {
  if (normals.rows() != num_points) {
    throw std::invalid_argument(name + ": expected " + std::to_string(num_points) + " normals (one per point), got " +
                                std::to_string(normals.rows()));
  }
  for (Eigen::Index i = 0; i < normals.rows(); ++i) {
    const double n = normals.row(i).norm();
    if (std::isnan(n) && allow_nan) continue;
    if (!std::isfinite(n) || std::abs(n - 1.0) > 1e-3) {
      throw std::invalid_argument(name + ": normal " + std::to_string(i) + " is not a finite unit vector (norm " +
                                  std::to_string(n) + ")");
    }
  }
}

}  // namespace posemotion::icp
