#pragma once
// In-plane roll theta_p between a matched template and the scene (report eq. 3.9,
// section 3.4.3). LINEMOD quantises gradient orientations to 8 bins (22.5 degrees), so
// the matched template alone fixes the roll only to that step. As section 3.4.3
// suggests, the template keeps the unquantised orientation of each feature; comparing it
// with the scene's unquantised orientation at the matched feature positions gives the
// residual roll to a fraction of a degree.
#include <opencv2/core.hpp>
#include <vector>

#include "pose/gradient_angles.hpp"

namespace posemotion::pose {

struct RollEstimate {
  double theta = 0.0;      // radians, counter-clockwise in the image as seen with y down
                           // (angles measured as atan2(dy, dx)); wraps to (-pi/2, pi/2]
  double resultant = 0.0;  // length of the mean doubled-angle vector in [0, 1] (1 = all agree)
  int inliers = 0;         // features within the inlier band of the final estimate
};

// Residual roll from pairs of gradient orientations (radians). Orientations are defined
// modulo pi (LINEMOD ignores the gradient's sign), so the circular mean is taken over
// doubled angles. Two passes: the mean of all pairs, then the mean of the pairs within
// `inlier_band` of it (robust to occluded or wrongly matched features).
// Throws std::invalid_argument when the sizes differ or no pair is finite.
RollEstimate estimate_inplane_roll(const std::vector<double>& template_angles, const std::vector<double>& scene_angles,
                                   double inlier_band = 0.3927 /* 22.5 degrees */);

// The same two passes from the doubled-angle unit vectors (cos 2d, sin 2d) of n orientation
// differences d = scene - template, without trigonometry but the final atan2: the inlier
// test |wrap(d - centre)| <= band is cos 2(d - centre) >= cos 2 band, a dot product with
// the coarse mean's unit vector. Throws std::invalid_argument when n is 0.
RollEstimate roll_from_doubled(const double* cos2, const double* sin2, size_t n,
                               double inlier_band = 0.3927 /* 22.5 degrees */);

// gradient_angles_at and gradient_angle_image: see pose/gradient_angles.hpp.

}  // namespace posemotion::pose
