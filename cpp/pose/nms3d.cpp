#include "pose/nms3d.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace posemotion::pose {

std::vector<int> nms_3d(const Eigen::Matrix<double, Eigen::Dynamic, 3>& positions, const std::vector<double>& scores,
                        const std::vector<int>& class_ids, const std::vector<double>& radius_per_class) {
  const auto n = static_cast<size_t>(positions.rows());
  if (scores.size() != n || class_ids.size() != n) {
    throw std::invalid_argument("nms_3d: positions, scores and class_ids must have the same length (" +
                                std::to_string(n) + ", " + std::to_string(scores.size()) + ", " +
                                std::to_string(class_ids.size()) + ")");
  }
  if (radius_per_class.empty()) throw std::invalid_argument("radius_per_class: give at least one radius");
  for (double r : radius_per_class) {
    if (!(r >= 0.0) || !std::isfinite(r))
      throw std::invalid_argument("radius_per_class: radii must be finite and >= 0");
  }
  if (!positions.allFinite()) throw std::invalid_argument("positions: contain NaN or infinity");
  for (size_t i = 0; i < n; ++i) {
    if (class_ids[i] < 0) throw std::invalid_argument("class_ids: must be >= 0");
    if (!std::isfinite(scores[i])) throw std::invalid_argument("scores: contain NaN or infinity");
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return scores[a] > scores[b]; });
  std::vector<int> kept;
  for (int i : order) {
    const int c = class_ids[i];
    const double r = radius_per_class[std::min<size_t>(static_cast<size_t>(c), radius_per_class.size() - 1)];
    bool suppressed = false;
    for (int k : kept) {
      if (class_ids[k] == c && (positions.row(k) - positions.row(i)).norm() < r) {
        suppressed = true;
        break;
      }
    }
    if (!suppressed) kept.push_back(i);
  }
  return kept;
}

}  // namespace posemotion::pose
