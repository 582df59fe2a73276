#include "pose/inplane_roll.hpp"

#include <cmath>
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

}  // namespace

RollEstimate roll_from_doubled(const double* cos2, const double* sin2, size_t n, double inlier_band) {
  if (!(inlier_band > 0.0)) throw std::invalid_argument("inlier_band: must be positive");
  if (n == 0) throw std::invalid_argument("scene_angles: no finite orientation pair to estimate the roll from");
  auto mean = [](double c, double s, size_t count, double centre) {
    RollEstimate r;
    r.theta = count ? wrap_half_pi(0.5 * std::atan2(s, c)) : centre;
    r.resultant = count ? std::hypot(c, s) / static_cast<double>(count) : 0.0;
    r.inliers = static_cast<int>(count);
    return r;
  };
  double c = 0.0, s = 0.0;
  for (size_t i = 0; i < n; ++i) c += cos2[i], s += sin2[i];
  const RollEstimate coarse = mean(c, s, n, 0.0);
  // A band of pi/2 or more takes every pair: a wrapped difference never lies further away.
  if (inlier_band >= kPi / 2) return coarse;
  // The coarse mean's doubled-angle unit vector (atan2(0, 0) = 0: the centre 0).
  const double len = std::hypot(c, s);
  const double cc = len > 0.0 ? c / len : 1.0, sc = len > 0.0 ? s / len : 0.0;
  const double threshold = std::cos(2.0 * inlier_band);
  double ci = 0.0, si = 0.0;
  size_t n_in = 0;
  for (size_t i = 0; i < n; ++i) {
    if (cos2[i] * cc + sin2[i] * sc < threshold) continue;
    ci += cos2[i];
    si += sin2[i];
    ++n_in;
  }
  if (n_in == 0) {
    RollEstimate out = coarse;
    out.inliers = 0;
    return out;
  }
  return mean(ci, si, n_in, coarse.theta);
}

RollEstimate estimate_inplane_roll(const std::vector<double>& template_angles, const std::vector<double>& scene_angles,
                                   double inlier_band) {
  if (template_angles.size() != scene_angles.size()) {
    throw std::invalid_argument("scene_angles: expected " + std::to_string(template_angles.size()) +
                                " angles (one per template feature), got " + std::to_string(scene_angles.size()));
  }
  if (!(inlier_band > 0.0)) throw std::invalid_argument("inlier_band: must be positive");
  // The doubled angle makes the difference's sign (pi apart) irrelevant: no wrapping needed.
  thread_local std::vector<double> cos2, sin2;
  cos2.clear();
  sin2.clear();
  for (size_t i = 0; i < template_angles.size(); ++i) {
    const double d = scene_angles[i] - template_angles[i];
    if (!std::isfinite(d)) continue;
    cos2.push_back(std::cos(2.0 * d));
    sin2.push_back(std::sin(2.0 * d));
  }
  return roll_from_doubled(cos2.data(), sin2.data(), cos2.size(), inlier_band);
}

}  // namespace posemotion::pose
