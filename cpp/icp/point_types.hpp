#pragma once
// Point-set types shared by the icp component. Points are rows of an N x 3
// row-major double matrix (metres), which maps one-to-one onto a NumPy (N, 3)
// float64 array; normals use the same layout (unit vectors, NaN where unknown).
#include <Eigen/Core>
#include <string>

namespace posemotion::icp {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// Throws std::invalid_argument("<name>: ...") when a row is not finite.
void require_finite(const Points& points, const std::string& name);

// Throws when the normals do not match the points row for row or are not unit length
// (NaN rows are allowed only when allow_nan is true).
void require_normals(const Points& normals, Eigen::Index num_points, const std::string& name, bool allow_nan = false);

}  // namespace posemotion::icp
