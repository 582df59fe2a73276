#pragma once
// The feature-depth check of a LINEMOD hypothesis (Hinterstoisser et al., ACCV 2012): the
// object origin's depth from the template's features (eq. 3.26, depth_from_features), then
// the share of the features whose expected depth the scene meets.
#include <opencv2/core.hpp>
#include <vector>

namespace posemotion::pose {

struct FeatureDepthCheck {
  double z;         // origin depth (metres); NaN when no feature sees a valid scene depth
  double fraction;  // features whose expected depth is met / features
};

// `depth_mm`: HxW CV_16U scene depth (millimetres, 0 = none). `xy`: the features' positions
// in the scene (pixels, rounded half to even); `feature_depth_mm`: their depths at training
// and `z_train_mm` the training origin depth. A feature's expected depth is its training
// depth shifted by the found origin's change; it is met when some pixel of the
// (2 window + 1)^2 neighbourhood holds a depth within `tolerance_mm` of it (silhouette
// features sit on depth edges, where a pixel of misplacement reads the background).
// std::invalid_argument for mismatched sizes, a non-positive tolerance, a negative window or
// a depth image of another type.
FeatureDepthCheck feature_depth_check(const cv::Mat& depth_mm, const std::vector<cv::Point2d>& xy,
                                      const std::vector<double>& feature_depth_mm, double z_train_mm,
                                      double tolerance_mm, int window);

}  // namespace posemotion::pose
