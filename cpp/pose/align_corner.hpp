#pragma once
// Box corner and in-plane roll of a LINEMOD match (report section 3.4.3, eq. 3.9).
//
// LINEMOD's spread responses make the similarity flat over +-T/2 pixels, so a match's
// corner is uncertain by a pixel or two, and sampling the scene's unquantised orientations
// at shifted positions biases the roll by degrees. The search: every corner within
// `radius` pixels of the match (then +-1 around the best) gets its roll by a fixed point
// (the features of a rolled object sit at rolled positions: sample at the rolled feature
// positions, re-estimate, repeat), and the corner whose orientations agree best over all
// features (resultant x inlier fraction) wins.
#include <opencv2/core.hpp>
#include <vector>

namespace posemotion::pose {

struct CornerRoll {
  cv::Point2d corner;     // box corner in the query image (pixels)
  double roll = 0.0;      // residual in-plane roll theta_p (radians, see RollEstimate)
  double quality = -1.0;  // resultant x inliers / features; -1: no corner had 3 orientations
};

// scene_angles: CV_64F orientation image of the query (gradient_angle_image; NaN = none).
// feature_xy: template features relative to the box corner; feature_angles: their
// unquantised training orientations; pivot: the rotation centre (same frame as
// feature_xy). Positions are rounded half to even (as numpy's rint).
CornerRoll align_corner_and_roll(const cv::Mat& scene_angles, const std::vector<cv::Point2d>& feature_xy,
                                 const std::vector<double>& feature_angles, cv::Point2d pivot, cv::Point2d corner,
                                 int radius, int roll_iterations = 6);

// One match of align_corners_and_rolls: the template's features (as above, not owned: they
// must outlive the call), its pivot and the match's corner.
struct AlignJob {
  const std::vector<cv::Point2d>* feature_xy = nullptr;
  const std::vector<double>* feature_angles = nullptr;
  cv::Point2d pivot, corner;
};

// align_corner_and_roll for every job, on `threads` threads (<= 0: all cores); the result
// of job i does not depend on the threads. `scene_orientations` is the angle image (then
// job i gets what align_corner_and_roll gives it) or, as a lookup instead of two sines per
// sample, the doubled-angle image of gradient_doubled_image (the same up to rounding).
std::vector<CornerRoll> align_corners_and_rolls(const cv::Mat& scene_orientations, const std::vector<AlignJob>& jobs,
                                                int radius, int roll_iterations, int threads);

}  // namespace posemotion::pose
