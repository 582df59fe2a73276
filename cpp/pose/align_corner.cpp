#include "pose/align_corner.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/parallel_for.hpp"
#include "pose/inplane_roll.hpp"

namespace posemotion::pose {

CornerRoll align_corner_and_roll(const cv::Mat& scene_angles, const std::vector<cv::Point2d>& feature_xy,
                                 const std::vector<double>& feature_angles, cv::Point2d pivot, cv::Point2d corner,
                                 int radius, int roll_iterations) {
  if (scene_angles.empty() || scene_angles.type() != CV_64FC1) {
    throw std::invalid_argument("scene_angles: expected an HxW float64 orientation image");
  }
  if (feature_xy.size() != feature_angles.size() || feature_xy.empty()) {
    throw std::invalid_argument("feature_angles: expected one angle per feature position (" +
                                std::to_string(feature_xy.size()) + " positions, " +
                                std::to_string(feature_angles.size()) + " angles)");
  }
  if (radius < 0) throw std::invalid_argument("radius: must be >= 0");
  if (roll_iterations < 1) throw std::invalid_argument("roll_iterations: must be >= 1");
  if (!std::isfinite(corner.x) || !std::isfinite(corner.y) || !std::isfinite(pivot.x) || !std::isfinite(pivot.y)) {
    throw std::invalid_argument("corner, pivot: must be finite");
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> sampled(feature_xy.size());
  // Scene orientations at the features rolled by theta about the pivot, corner c; false
  // when fewer than 3 are defined (then no roll is estimated there).
  auto roll_at = [&](cv::Point2d c, double theta, RollEstimate* out) {
    const double co = std::cos(theta), si = std::sin(theta);
    int finite = 0;
    for (size_t i = 0; i < feature_xy.size(); ++i) {
      const double dx = feature_xy[i].x - pivot.x, dy = feature_xy[i].y - pivot.y;
      const double x = std::nearbyint((pivot.x + (co * dx - si * dy)) + c.x);
      const double y = std::nearbyint((pivot.y + (si * dx + co * dy)) + c.y);
      double a = nan;
      if (x >= 0 && y >= 0 && x < scene_angles.cols && y < scene_angles.rows) {
        a = scene_angles.at<double>(static_cast<int>(y), static_cast<int>(x));
      }
      sampled[i] = a;
      finite += std::isfinite(a) ? 1 : 0;
    }
    if (finite < 3) return false;
    *out = estimate_inplane_roll(feature_angles, sampled);
    return true;
  };
  CornerRoll best;
  best.corner = corner;
  auto search = [&](cv::Point2d centre, int rad) {
    for (int dy = -rad; dy <= rad; ++dy) {
      for (int dx = -rad; dx <= rad; ++dx) {
        const cv::Point2d c(centre.x + dx, centre.y + dy);
        double theta = 0.0;
        RollEstimate r;
        bool ok = false;
        for (int it = 0; it < roll_iterations; ++it) {
          ok = roll_at(c, theta, &r);
          if (!ok) break;
          const double step = r.theta - theta;
          theta = r.theta;
          if (std::abs(step) < 1e-3) break;
        }
        const double quality = ok ? r.resultant * r.inliers / static_cast<double>(feature_xy.size()) : -1.0;
        if (quality > best.quality) {
          best.quality = quality;
          best.corner = c;
          best.roll = theta;
        }
      }
    }
  };
  if (radius > 0) {
    search(corner, radius);
    search(best.corner, 1);
  } else {
    search(corner, 0);
  }
  return best;
}

std::vector<CornerRoll> align_corners_and_rolls(const cv::Mat& scene_angles, const std::vector<AlignJob>& jobs,
                                                int radius, int roll_iterations, int threads) {
  for (const AlignJob& j : jobs)
    if (!j.feature_xy || !j.feature_angles) throw std::invalid_argument("jobs: a job without features");
  std::vector<CornerRoll> out(jobs.size());
  // Radius-0 jobs take microseconds: threads only pay for searches.
  const int n_threads = radius > 0 ? geometry::resolve_thread_count(threads, jobs.size()) : 1;
  geometry::parallel_for_index(jobs.size(), n_threads, [&](size_t i) {
    const AlignJob& j = jobs[i];
    out[i] = align_corner_and_roll(scene_angles, *j.feature_xy, *j.feature_angles, j.pivot, j.corner, radius,
                                   roll_iterations);
  });
  return out;
}

}  // namespace posemotion::pose
