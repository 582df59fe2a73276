#pragma once
// Pinhole camera intrinsics in the OpenCV convention: camera x right, y down, z forward
// (optical axis); a camera-frame point (x, y, z), z > 0, projects to
//   u = fx x/z + s y/z + cx,  v = fy y/z + cy,
// with pixel centres at integer (u, v): pixel (col, row) covers [col-0.5, col+0.5) x
// [row-0.5, row+0.5) and is sampled at its centre (col, row).
#include <Eigen/Core>

namespace posemotion::render {

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0, skew = 0;
};

// From a 3x3 K = [fx s cx; 0 fy cy; 0 0 1]; throws std::invalid_argument("K: ...")
// for non-finite entries, fx or fy <= 0, or a last two rows other than the above.
Intrinsics intrinsics_from_matrix(const Eigen::Matrix3d& K);

// The camera of an image resampled by `scale` (0.5: half the width and height): pixel
// centres map as u' = scale (u + 1/2) - 1/2, so a point projects to the same place of the
// picture whatever the scale.
Intrinsics scaled_intrinsics(const Intrinsics& K, double scale);

}  // namespace posemotion::render
