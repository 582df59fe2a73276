#include "pose/align_corner.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry/parallel_for.hpp"
#include "pose/inplane_roll.hpp"

namespace posemotion::pose {
namespace {

// The scene's doubled-angle vector (cos 2a, sin 2a) at a pixel inside the image; false
// where the orientation is undefined. From an angle image (two sines per sample) ...
struct FromAngles {
  const cv::Mat& angles;
  bool operator()(int x, int y, double* c, double* s) const {
    const double a = angles.at<double>(y, x);
    if (!std::isfinite(a)) return false;
    *c = std::cos(2.0 * a);
    *s = std::sin(2.0 * a);
    return true;
  }
};

// ... or from a doubled-angle image (gradient_doubled_image: a lookup).
struct FromDoubled {
  const cv::Mat& doubled;
  bool operator()(int x, int y, double* c, double* s) const {
    const float* p = doubled.ptr<float>(y) + 2 * x;
    if (!std::isfinite(p[0]) || !std::isfinite(p[1])) return false;
    *c = p[0];
    *s = p[1];
    return true;
  }
};

// Rounds half to even as std::nearbyint in the default rounding mode, inline (a library
// call on baseline x86-64, a third of a sample's cost): adding and subtracting 1.5 x 2^52
// leaves no fraction bits. Exact for |v| < 2^51; beyond, and for NaN, the result lies
// outside any image, as the true rounding does. (No -ffast-math: the compiler keeps the
// two roundings.)
inline double round_half_even(double v) {
  constexpr double kShift = 6755399441055744.0;
  return (v + kShift) - kShift;
}

void check_job(const std::vector<cv::Point2d>& feature_xy, const std::vector<double>& feature_angles, cv::Point2d pivot,
               cv::Point2d corner, int radius, int roll_iterations) {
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
}

template <class Sample>
CornerRoll search(const Sample& sample, cv::Size size, const std::vector<cv::Point2d>& feature_xy,
                  const std::vector<double>& feature_angles, cv::Point2d pivot, cv::Point2d corner, int radius,
                  int roll_iterations) {
  const size_t n = feature_xy.size();
  // Per feature: its offset from the pivot and the training orientation's doubled-angle
  // vector, conjugated below, so that a pair's difference vector e^{2i(s - t)} is one
  // complex product. Buffers per call (a job's 60-odd features; thread_local lookups in
  // the sample loop cost a sixth of the search).
  std::vector<double> ox(n), oy(n), tc(n), ts(n), dc(n), ds(n);
  for (size_t i = 0; i < n; ++i) {
    ox[i] = feature_xy[i].x - pivot.x;
    oy[i] = feature_xy[i].y - pivot.y;
    tc[i] = std::cos(2.0 * feature_angles[i]);
    ts[i] = std::sin(2.0 * feature_angles[i]);
  }
  // The roll estimate from the scene orientations at the features rolled by theta about the
  // pivot, corner c; false when fewer than 3 pairs are defined there.
  auto roll_at = [&](cv::Point2d c, double theta, RollEstimate* out) {
    const double co = std::cos(theta), si = std::sin(theta);
    const double px = pivot.x + c.x, py = pivot.y + c.y;
    size_t m = 0;
    for (size_t i = 0; i < n; ++i) {
      const double x = round_half_even(px + (co * ox[i] - si * oy[i]));
      const double y = round_half_even(py + (si * ox[i] + co * oy[i]));
      if (!(x >= 0 && y >= 0 && x < size.width && y < size.height)) continue;
      double sc, ss;
      if (!sample(static_cast<int>(x), static_cast<int>(y), &sc, &ss)) continue;
      const double pc = sc * tc[i] + ss * ts[i], ps = ss * tc[i] - sc * ts[i];
      if (!std::isfinite(pc) || !std::isfinite(ps)) continue;
      dc[m] = pc;
      ds[m] = ps;
      ++m;
    }
    if (m < 3) return false;
    *out = roll_from_doubled(dc.data(), ds.data(), m);
    return true;
  };
  CornerRoll best;
  best.corner = corner;
  // Every corner within `rad` of `centre`: the roll's fixed point from 0, and its quality.
  auto scan = [&](cv::Point2d centre, int rad) {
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
        const double quality = ok ? r.resultant * r.inliers / static_cast<double>(n) : -1.0;
        if (quality > best.quality) {
          best.quality = quality;
          best.corner = c;
          best.roll = theta;
        }
      }
    }
  };
  scan(corner, radius);
  if (radius > 0) scan(best.corner, 1);
  return best;
}

}  // namespace

CornerRoll align_corner_and_roll(const cv::Mat& scene_angles, const std::vector<cv::Point2d>& feature_xy,
                                 const std::vector<double>& feature_angles, cv::Point2d pivot, cv::Point2d corner,
                                 int radius, int roll_iterations) {
  if (scene_angles.empty() || scene_angles.type() != CV_64FC1) {
    throw std::invalid_argument("scene_angles: expected an HxW float64 orientation image");
  }
  check_job(feature_xy, feature_angles, pivot, corner, radius, roll_iterations);
  return search(FromAngles{scene_angles}, scene_angles.size(), feature_xy, feature_angles, pivot, corner, radius,
                roll_iterations);
}

std::vector<CornerRoll> align_corners_and_rolls(const cv::Mat& scene_orientations, const std::vector<AlignJob>& jobs,
                                                int radius, int roll_iterations, int threads) {
  const int type = scene_orientations.type();
  if (scene_orientations.empty() || (type != CV_64FC1 && type != CV_32FC2)) {
    throw std::invalid_argument(
        "scene_orientations: expected an HxW float64 angle image or an HxWx2 float32 doubled-angle image");
  }
  for (const AlignJob& j : jobs) {
    if (!j.feature_xy || !j.feature_angles) throw std::invalid_argument("jobs: a job without features");
    check_job(*j.feature_xy, *j.feature_angles, j.pivot, j.corner, radius, roll_iterations);
  }
  std::vector<CornerRoll> out(jobs.size());
  // A radius-0 job takes about 15 us: threads pay for searches, or for many such jobs.
  constexpr size_t kJobsPerThread = 64;
  const size_t work = radius > 0 ? jobs.size() : jobs.size() / kJobsPerThread;
  const int n_threads = work > 1 ? geometry::resolve_thread_count(threads, work) : 1;
  const FromAngles from_angles{scene_orientations};
  const FromDoubled from_doubled{scene_orientations};
  geometry::parallel_for_index(jobs.size(), n_threads, [&](size_t i) {
    const AlignJob& j = jobs[i];
    out[i] = type == CV_32FC2 ? search(from_doubled, scene_orientations.size(), *j.feature_xy, *j.feature_angles,
                                       j.pivot, j.corner, radius, roll_iterations)
                              : search(from_angles, scene_orientations.size(), *j.feature_xy, *j.feature_angles,
                                       j.pivot, j.corner, radius, roll_iterations);
  });
  return out;
}

}  // namespace posemotion::pose
