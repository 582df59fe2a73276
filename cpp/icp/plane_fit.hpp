#pragma once
// Robust plane fit n.x + d = 0 (support planes under objects): RANSAC (PCL), then least
// squares over the inliers, twice.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "icp/point_types.hpp"

namespace posemotion::icp {

struct PlaneFit {
  Eigen::Vector3d normal;        // unit, n_z <= 0 (towards a camera looking along +z)
  double d = 0.0;                // n.x + d = 0 on the plane
  std::vector<uint8_t> inliers;  // 1 where |n.p + d| <= threshold, per point
};

// RANSAC with PCL's SampleConsensusModelPlane and RandomSampleConsensus (fixed seed:
// deterministic), inlier distance `threshold` (metres), at most `iterations` samples; then
// two least-squares refits, each over the points within `threshold` of the previous plane:
// the plane through their centroid whose normal is the smallest right singular vector of the
// centred points (total least squares). The normal is flipped so that n_z <= 0.
// std::nullopt with fewer than 3 points, when RANSAC finds no plane or a refit has fewer than
// 3 inliers. Throws std::invalid_argument for non-finite points, threshold <= 0 or
// iterations < 1, and std::runtime_error when the library was built without PCL.
std::optional<PlaneFit> fit_plane(const Points& points, double threshold, int iterations = 300);

}  // namespace posemotion::icp
