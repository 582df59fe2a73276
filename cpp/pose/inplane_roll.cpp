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

RollEstimate estimate_inplane_roll(const std::vector<double>& template_angles, const std::vector<double>& scene_angles,
                                   double inlier_band) {
  if (template_angles.size() != scene_angles.size()) {
    throw std::invalid_argument("scene_angles: expected " + std::to_string(template_angles.size()) +
                                " angles (one per template feature), got " + std::to_string(scene_angles.size()));
  }
  if (!(inlier_band > 0.0)) throw std::invalid_argument("inlier_band: must be positive");
  // Per pair: the wrapped difference and its doubled-angle unit vector, computed once and
  // shared by both passes (the same values in the same order as computing them per pass).
  thread_local std::vector<double> diffs, cos2, sin2;
  diffs.clear();
  cos2.clear();
  sin2.clear();
  for (size_t i = 0; i < template_angles.size(); ++i) {
    const double d = scene_angles[i] - template_angles[i];
    if (!std::isfinite(d)) continue;
    const double w = wrap_half_pi(d);
    diffs.push_back(w);
    cos2.push_back(std::cos(2.0 * w));
    sin2.push_back(std::sin(2.0 * w));
  }
  if (diffs.empty()) throw std::invalid_argument("scene_angles: no finite orientation pair to estimate the roll from");

  // `band` >= pi/2 takes every pair: a wrapped difference never lies further than pi/2.
  auto doubled_mean = [&](double centre, double band, int* count) {
    const bool all = band >= kPi / 2;
    double c = 0.0, s = 0.0;
    int n = 0;
    for (size_t i = 0; i < diffs.size(); ++i) {
      if (!all && std::abs(wrap_half_pi(diffs[i] - centre)) > band) continue;
      c += cos2[i];
      s += sin2[i];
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

}  // namespace posemotion::pose
