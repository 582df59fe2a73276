#pragma once
// Non-maximum suppression of pose hypotheses in 3-D: several templates (neighbouring
// views, neighbouring image positions) fire on one object; LINEMOD's image-space NMS keeps
// some of them because their boxes differ. Two hypotheses of the same class whose object
// origins are closer than `radius` (metres, typically a fraction of the object diameter)
// describe the same object; the better-scored one is kept.
#include <Eigen/Core>
#include <vector>

namespace posemotion::pose {

// positions: (N, 3) origins in metres; scores: N (higher is better); class_ids: N;
// radius_per_class: radius for class c is radius_per_class[c] (or the last entry if the
// vector is shorter; one entry = the same radius for all). Returns the indices kept, best
// first. Ties in score keep the lower index (deterministic).
std::vector<int> nms_3d(const Eigen::Matrix<double, Eigen::Dynamic, 3>& positions, const std::vector<double>& scores,
                        const std::vector<int>& class_ids, const std::vector<double>& radius_per_class);

}  // namespace posemotion::pose
