#include "motion/motion_sequence.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace posemotion::motion {

MotionSequence::MotionSequence(const std::vector<Eigen::Matrix4d>& poses, const std::vector<MotionLimits>& limits,
                               const std::vector<double>& rests, double start_time) {
  if (poses.size() < 2) {
    throw std::invalid_argument("poses: a sequence needs at least 2 poses, got " + std::to_string(poses.size()));
  }
  const std::size_t n = poses.size() - 1;
  if (limits.size() != 1 && limits.size() != n) {
    throw std::invalid_argument("limits: expected 1 or " + std::to_string(n) + " limit sets (one per motion), got " +
                                std::to_string(limits.size()));
  }
  if (!(rests.size() == 1 || rests.size() == n - 1 || (rests.empty() && n == 1))) {
    throw std::invalid_argument("rest: expected 1 or " + std::to_string(n - 1) +
                                " rest periods (one between consecutive motions), got " + std::to_string(rests.size()));
  }
  for (double r : rests) {
    if (!(std::isfinite(r) && r >= 0.0)) {
      std::ostringstream msg;
      msg << "rest: rest periods must be finite and >= 0, got " << r;
      throw std::invalid_argument(msg.str());
    }
  }
  if (!std::isfinite(start_time)) throw std::invalid_argument("start_time: must be finite");
  motions_.reserve(n);
  start_times_.reserve(n);
  double t = start_time;
  for (std::size_t i = 0; i < n; ++i) {
    const MotionLimits& lim = limits.size() == 1 ? limits[0] : limits[i];
    try {
      motions_.emplace_back(poses[i], poses[i + 1], lim);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("motion " + std::to_string(i) + " (poses[" + std::to_string(i) + "] -> poses[" +
                                  std::to_string(i + 1) + "]): " + e.what());
    }
    start_times_.push_back(t);
    const double rest = rests.empty() ? 0.0 : (rests.size() == 1 ? rests[0] : rests[std::min(i, rests.size() - 1)]);
    t += motions_.back().duration() + rest;  // eq. 5.6
  }
}

std::size_t MotionSequence::index_at(double t) const {
  // Last n with t_s[n] <= t (0 before the start).
  const auto it = std::upper_bound(start_times_.begin(), start_times_.end(), t);
  return it == start_times_.begin() ? 0 : static_cast<std::size_t>(it - start_times_.begin()) - 1;
}

SetPoint MotionSequence::sample(double t) const {
  if (std::isnan(t)) throw std::invalid_argument("t: time is NaN");
  const std::size_t i = index_at(t);
  return motions_[i].sample(t - start_times_[i]);
}

Eigen::Matrix4d MotionSequence::pose(double t) const {
  if (std::isnan(t)) throw std::invalid_argument("t: time is NaN");
  const std::size_t i = index_at(t);
  return motions_[i].pose(t - start_times_[i]);
}

}  // namespace posemotion::motion
