#include "pose/inplane_roll.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace posemotion::pose {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Wraps an orientation difference (defined modulo pi) into (-pi/2, pi/2].
double wrap_half_pi(double a) {
  a = std::remainder(a, kPi);
  if (a <= -kPi / 2) a += kPi;
  return a;
}

// Normalised 5-tap binomial kernel (1 4 6 4 1)/16: a cheap Gaussian (sigma = 1) for the
// local windows; the exact smoothing matters little for the orientation.
constexpr double kSmooth[5] = {1.0 / 16, 4.0 / 16, 6.0 / 16, 4.0 / 16, 1.0 / 16};

}  // namespace

RollEstimate estimate_inplane_roll(const std::vector<double>& template_angles,
                                   const std::vector<double>& scene_angles, double inlier_band) {
  if (template_angles.size() != scene_angles.size()) {
    throw std::invalid_argument("scene_angles: expected " + std::to_string(template_angles.size()) +
                                " angles (one per template feature), got " +
                                std::to_string(scene_angles.size()));
  }
  if (!(inlier_band > 0.0)) throw std::invalid_argument("inlier_band: must be positive");
  std::vector<double> diffs;
  diffs.reserve(template_angles.size());
  for (size_t i = 0; i < template_angles.size(); ++i) {
    const double d = scene_angles[i] - template_angles[i];
    if (std::isfinite(d)) diffs.push_back(wrap_half_pi(d));
  }
  if (diffs.empty()) throw std::invalid_argument("scene_angles: no finite orientation pair to estimate the roll from");

  auto doubled_mean = [&](double centre, double band, int* count) {
    double c = 0.0, s = 0.0;
    int n = 0;
    for (double d : diffs) {
      if (std::abs(wrap_half_pi(d - centre)) > band) continue;
      c += std::cos(2.0 * d);
      s += std::sin(2.0 * d);
      ++n;
    }
    *count = n;
    RollEstimate r;
    r.theta = n ? wrap_half_pi(0.5 * std::atan2(s, c)) : centre;
    r.resultant = n ? std::hypot(c, s) / n : 0.0;
    return r;
  };
  int n_all = 0;
  const RollEstimate coarse = doubled_mean(0.0, kPi, &n_all);
  int n_in = 0;
  RollEstimate fine = doubled_mean(coarse.theta, inlier_band, &n_in);
  fine.inliers = n_in;
  if (n_in == 0) {
    RollEstimate out = coarse;
    out.inliers = 0;
    return out;
  }
  return fine;
}

std::vector<double> gradient_angles_at(const cv::Mat& color, const std::vector<cv::Point>& pixels,
                                       double min_magnitude) {
  if (color.empty() || color.type() != CV_8UC3) {
    throw std::invalid_argument("color: expected an HxWx3 uint8 image");
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> angles(pixels.size(), nan);
  // Window: 3x3 Sobel on a 5x5-smoothed image needs a radius of 1 + 2 = 3 pixels.
  constexpr int R = 3;
  for (size_t k = 0; k < pixels.size(); ++k) {
    const cv::Point p = pixels[k];
    if (p.x < R || p.y < R || p.x >= color.cols - R || p.y >= color.rows - R) continue;
    // Smoothed values of the 3x3 neighbourhood, per channel.
    double sm[3][3][3];
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        double acc[3] = {0, 0, 0};
        for (int j = -2; j <= 2; ++j) {
          const cv::Vec3b* row = color.ptr<cv::Vec3b>(p.y + dy + j);
          for (int i = -2; i <= 2; ++i) {
            const double w = kSmooth[j + 2] * kSmooth[i + 2];
            const cv::Vec3b& v = row[p.x + dx + i];
            acc[0] += w * v[0];
            acc[1] += w * v[1];
            acc[2] += w * v[2];
          }
        }
        for (int c = 0; c < 3; ++c) sm[dy + 1][dx + 1][c] = acc[c];
      }
    }
    double best_mag2 = -1.0, best_gx = 0.0, best_gy = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double gx = (sm[0][2][c] + 2 * sm[1][2][c] + sm[2][2][c]) - (sm[0][0][c] + 2 * sm[1][0][c] + sm[2][0][c]);
      const double gy = (sm[2][0][c] + 2 * sm[2][1][c] + sm[2][2][c]) - (sm[0][0][c] + 2 * sm[0][1][c] + sm[0][2][c]);
      const double mag2 = gx * gx + gy * gy;
      if (mag2 > best_mag2) {
        best_mag2 = mag2;
        best_gx = gx;
        best_gy = gy;
      }
    }
    if (best_mag2 >= min_magnitude * min_magnitude) angles[k] = std::atan2(best_gy, best_gx);
  }
  return angles;
}

}  // namespace posemotion::pose
