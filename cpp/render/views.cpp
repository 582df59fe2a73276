#include "render/views.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace posemotion::render {
namespace {
constexpr double kPi = 3.14159265358979323846;
// Directions this close to an elevation bound count as inside it (icosphere vertices on
// the equator must survive a [0, 90] degree filter despite rounding).
constexpr double kElevationSlack = 1e-9;
}  // namespace

std::vector<Eigen::Vector3d> icosphere_directions(int subdivisions) {
  if (subdivisions < 0 || subdivisions > 8) {
    throw std::invalid_argument("subdivisions: must be in [0, 8], got " + std::to_string(subdivisions));
  }
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                                    {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<std::array<int, 3>> faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                           {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                           {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                           {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const int index = static_cast<int>(v.size()) - 1;
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<std::array<int, 3>> next;
    next.reserve(faces.size() * 4);
    for (const auto& f : faces) {
      const int a = mid(f[0], f[1]), b = mid(f[1], f[2]), c = mid(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    faces.swap(next);
  }
  return v;
}

std::vector<Eigen::Vector3d> fibonacci_directions(int n, double min_elevation, double max_elevation) {
  if (n <= 0) throw std::invalid_argument("n: number of views must be positive, got " + std::to_string(n));
  if (n > kMaxViews)
    throw std::invalid_argument("n: " + std::to_string(n) + " views are more than the budget of " +
                                std::to_string(kMaxViews));
  const double z_lo = std::sin(min_elevation), z_hi = std::sin(max_elevation);
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    // Equal steps in z give equal areas (Archimedes' hat-box theorem); the +0.5
    // keeps the points off the band's edges.
    const double z = z_hi - (z_hi - z_lo) * (i + 0.5) / n;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden_angle * i;
    out.emplace_back(rho * std::cos(phi), rho * std::sin(phi), z);
  }
  return out;
}

Eigen::Matrix4d look_at_origin(const Eigen::Vector3d& position, double inplane) {
  const double r = position.norm();
  if (!(r > 0.0) || !position.allFinite()) {
    throw std::invalid_argument("position: camera position must be finite and away from the origin");
  }
  const Eigen::Vector3d z_cam = -position / r;
  const Eigen::Vector3d up(0, 0, 1);
  Eigen::Vector3d tangent = up - up.dot(z_cam) * z_cam;  // projection of +z on the image plane
  Eigen::Vector3d y_cam;
  if (tangent.norm() < 1e-9) {
    y_cam = z_cam.z() < 0.0 ? Eigen::Vector3d(1, 0, 0) : Eigen::Vector3d(-1, 0, 0);  // pole limit
  } else {
    y_cam = -tangent.normalized();
  }
  const Eigen::Vector3d x_cam = y_cam.cross(z_cam);
  Eigen::Matrix3d R_cam_obj;
  R_cam_obj.row(0) = x_cam.transpose();
  R_cam_obj.row(1) = y_cam.transpose();
  R_cam_obj.row(2) = z_cam.transpose();
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(inplane, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Rz * R_cam_obj;
  T.topRightCorner<3, 1>() = -(Rz * R_cam_obj) * position;
  return T;
}

ViewSet sample_views(const ViewSpec& spec) {
  const double lo = spec.min_elevation, hi = spec.max_elevation;
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo < -kPi / 2 - 1e-12 || hi > kPi / 2 + 1e-12 || lo > hi) {
    std::ostringstream msg;
    msg << "elevation: expected -90 <= min <= max <= 90 degrees, got (" << lo * 180 / kPi << ", " << hi * 180 / kPi
        << ")";
    throw std::invalid_argument(msg.str());
  }
  if (spec.radii.empty()) throw std::invalid_argument("radius: at least one distance is needed");
  for (double r : spec.radii) {
    if (!(std::isfinite(r) && r > 0.0)) {
      std::ostringstream msg;
      msg << "radius: distances must be finite and positive (metres), got " << r;
      throw std::invalid_argument(msg.str());
    }
  }
  if (spec.inplane.empty()) throw std::invalid_argument("inplane: at least one angle is needed");
  for (double a : spec.inplane) {
    if (!std::isfinite(a)) throw std::invalid_argument("inplane: angles must be finite");
  }
  const size_t per_direction = spec.radii.size() * spec.inplane.size();
  if (per_direction > static_cast<size_t>(kMaxViews))
    throw std::invalid_argument("radius, inplane: " + std::to_string(per_direction) +
                                " poses per direction are more than the budget of " + std::to_string(kMaxViews));
  ViewSet set;
  if (spec.method == "fibonacci") {
    set.directions = fibonacci_directions(spec.n, lo, hi);
  } else if (spec.method == "icosahedron") {
    for (const auto& d : icosphere_directions(spec.subdivisions)) {
      const double e = std::asin(std::clamp(d.z(), -1.0, 1.0));
      if (e >= lo - kElevationSlack && e <= hi + kElevationSlack) set.directions.push_back(d);
    }
  } else {
    throw std::invalid_argument("method: expected 'fibonacci' or 'icosahedron', got '" + spec.method + "'");
  }
  const size_t total = set.directions.size() * spec.radii.size() * spec.inplane.size();
  set.T_cam_obj.reserve(total);
  if (set.directions.size() * per_direction > static_cast<size_t>(kMaxViews))
    throw std::invalid_argument("n: " + std::to_string(set.directions.size() * per_direction) +
                                " views are more than the budget of " + std::to_string(kMaxViews));
  for (size_t d = 0; d < set.directions.size(); ++d) {
    for (size_t r = 0; r < spec.radii.size(); ++r) {
      for (size_t a = 0; a < spec.inplane.size(); ++a) {
        set.T_cam_obj.push_back(look_at_origin(spec.radii[r] * set.directions[d], spec.inplane[a]));
        set.direction_index.push_back(static_cast<int>(d));
        set.radius_index.push_back(static_cast<int>(r));
        set.inplane_index.push_back(static_cast<int>(a));
      }
    }
  }
  return set;
}

}  // namespace posemotion::render
