#pragma once
// Nearest-neighbour distances between two point sets (k-d tree of icp/kdtree.hpp).
#include <Eigen/Core>

#include "icp/point_types.hpp"

namespace posemotion::icp {

// For each row of query, the Euclidean distance (metres) to its nearest neighbour among
// points; +inf for every query when points is empty. num_threads <= 0: all OpenMP threads.
// Throws std::invalid_argument when a row of either set is not finite.
Eigen::VectorXd nearest_distances(const Points& query, const Points& points, int num_threads = 0);

}  // namespace posemotion::icp
