#include "motion/motion_limits.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace posemotion::motion {
namespace {
void check(const Limit& l, const char* name) {
  const int n = l.per_axis ? 3 : 1;
  for (int i = 0; i < n; ++i) {
    const double v = l.value[i];
    if (!(std::isfinite(v) && v > 0.0)) {
      std::ostringstream msg;
      msg << name << ": limit must be finite and > 0";
      if (l.per_axis)
        msg << " on every axis (axis "
            << "xyz"[i] << ")";
      msg << ", got " << v;
      throw std::invalid_argument(msg.str());
    }
  }
}
}  // namespace

double Limit::along(const Eigen::Vector3d& u) const {
  if (!per_axis) return value.x();
  double k = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double c = std::abs(u[i]);
    if (c > 0.0) k = std::min(k, value[i] / c);
  }
  return k;
}

bool Limit::admits(const Eigen::Vector3d& x, double rel) const {
  if (!per_axis) return x.norm() <= value.x() * (1.0 + rel);
  for (int i = 0; i < 3; ++i) {
    if (std::abs(x[i]) > value[i] * (1.0 + rel)) return false;
  }
  return true;
}

void MotionLimits::validate() const {
  check(linear_velocity, "linear_velocity");
  check(linear_acceleration, "linear_acceleration");
  check(linear_jerk, "linear_jerk");
  check(angular_velocity, "angular_velocity");
  check(angular_acceleration, "angular_acceleration");
  check(angular_jerk, "angular_jerk");
  if (!point.allFinite()) {
    std::ostringstream msg;
    msg << "point: must be finite, got (" << point.x() << ", " << point.y() << ", " << point.z() << ")";
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace posemotion::motion
