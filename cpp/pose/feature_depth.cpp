#include "pose/feature_depth.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "pose/pose_from_match.hpp"

namespace posemotion::pose {

FeatureDepthCheck feature_depth_check(const cv::Mat& depth_mm, const std::vector<cv::Point2d>& xy,
                                      const std::vector<double>& feature_depth_mm, double z_train_mm,
                                      double tolerance_mm, int window) {
  if (depth_mm.type() != CV_16U || depth_mm.dims != 2)
    throw std::invalid_argument("depth: expected an HxW uint16 image (millimetres)");
  if (xy.size() != feature_depth_mm.size())
    throw std::invalid_argument("feature_depth_mm: expected one depth per feature position (" +
                                std::to_string(xy.size()) + "), got " + std::to_string(feature_depth_mm.size()));
  if (!(tolerance_mm > 0.0) || !std::isfinite(tolerance_mm))
    throw std::invalid_argument("tolerance_mm: must be positive and finite");
  if (window < 0 || window > 64) throw std::invalid_argument("window: expected 0 to 64 pixels");
  const int W = depth_mm.cols, H = depth_mm.rows;
  // Rounded feature pixels; positions too far out to round to an int read nothing.
  std::vector<int> u(xy.size()), v(xy.size());
  std::vector<double> scene(xy.size(), 0.0);
  bool any = false;
  for (size_t i = 0; i < xy.size(); ++i) {
    const double x = std::nearbyint(xy[i].x), y = std::nearbyint(xy[i].y);
    const bool finite = std::abs(x) < 1e9 && std::abs(y) < 1e9;
    u[i] = finite ? static_cast<int>(x) : std::numeric_limits<int>::min() / 2;
    v[i] = finite ? static_cast<int>(y) : std::numeric_limits<int>::min() / 2;
    if (u[i] >= 0 && u[i] < W && v[i] >= 0 && v[i] < H) {
      scene[i] = depth_mm.at<uint16_t>(v[i], u[i]);
      any = any || scene[i] > 0.0;
    }
  }
  if (!any) return {std::numeric_limits<double>::quiet_NaN(), 0.0};
  const OriginDepth od = depth_from_features(scene, feature_depth_mm, z_train_mm, tolerance_mm);
  const double shift = 1000.0 * od.z - z_train_mm;
  size_t met = 0;
  for (size_t i = 0; i < xy.size(); ++i) {
    const double expected = feature_depth_mm[i] + shift;
    bool ok = false;
    for (int dy = -window; dy <= window && !ok; ++dy) {
      const int y = v[i] + dy;
      if (y < 0 || y >= H) continue;
      const uint16_t* row = depth_mm.ptr<uint16_t>(y);
      for (int dx = -window; dx <= window && !ok; ++dx) {
        const int x = u[i] + dx;
        if (x < 0 || x >= W || row[x] == 0) continue;
        ok = std::abs(static_cast<double>(row[x]) - expected) <= tolerance_mm;
      }
    }
    met += ok ? 1 : 0;
  }
  return {od.z, xy.empty() ? 0.0 : static_cast<double>(met) / static_cast<double>(xy.size())};
}

}  // namespace posemotion::pose
