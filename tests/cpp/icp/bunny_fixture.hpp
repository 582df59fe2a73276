#pragma once
// The Stanford bunny scans of tests/data/bunny_icp and their ground truth.
//
// bun.conf lists for each scan "bmesh file tx ty tz qx qy qz qw". Measured on the data
// (../shared/README.md, re-checked in test_bunny_icp.cpp): scan points map into the
// common frame as x' = R^T x + t with R the matrix of the quaternion, i.e.
// T_common_scan = [R^T, t]. Hence T_bun000_bun045 = T_common_000^-1 T_common_045.
#include <Eigen/Geometry>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "icp/point_types.hpp"
#include "io/point_cloud.hpp"

namespace posemotion::test {

inline std::string bunny_dir() {
  const char* env = std::getenv("POSEMOTION_SOURCE_DIR");
  return std::string(env ? env : POSEMOTION_SOURCE_DIR) + "/tests/data/bunny_icp/";
}

inline Eigen::Matrix4d T_common_scan(const std::string& scan) {
  std::ifstream in(bunny_dir() + "bun.conf");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string word, file;
    ls >> word >> file;
    if (word != "bmesh" || file != scan) continue;
    double tx, ty, tz, qx, qy, qz, qw;
    ls >> tx >> ty >> tz >> qx >> qy >> qz >> qw;
    const Eigen::Matrix3d R = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = R.transpose();
    T.topRightCorner<3, 1>() = Eigen::Vector3d(tx, ty, tz);
    return T;
  }
  throw std::runtime_error("bun.conf has no entry for " + scan);
}

// The bun.conf poses between the two scans the suites register: T_bun000_bun045 maps bun045
// points into the bun000 frame, T_bun045_bun000 is its inverse (both from T_common_scan).
inline Eigen::Matrix4d T_bun000_bun045() { return T_common_scan("bun000.ply").inverse() * T_common_scan("bun045.ply"); }
inline Eigen::Matrix4d T_bun045_bun000() { return T_common_scan("bun045.ply").inverse() * T_common_scan("bun000.ply"); }

inline icp::Points load_points(const std::string& file) { return io::read_point_cloud(bunny_dir() + file).points; }

inline Eigen::Matrix4d read_matrix4(const std::string& file) {
  std::ifstream in(bunny_dir() + file);
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      if (!(in >> T(r, c))) throw std::runtime_error("cannot read 4x4 matrix from " + file);
  return T;
}

inline double rotation_error_deg(const Eigen::Matrix4d& A, const Eigen::Matrix4d& B) {
  const Eigen::Matrix3d D = A.topLeftCorner<3, 3>() * B.topLeftCorner<3, 3>().transpose();
  return Eigen::AngleAxisd(D).angle() * 180.0 / M_PI;
}

inline double translation_error(const Eigen::Matrix4d& A, const Eigen::Matrix4d& B) {
  return (A.topRightCorner<3, 1>() - B.topRightCorner<3, 1>()).norm();
}

// T_gt perturbed by a rotation of angle_rad about a random axis through the centroid of
// the source in the target frame, then by a translation of length offset in a random direction.
template <class Rng>
Eigen::Matrix4d perturb(const Eigen::Matrix4d& T_gt, const Eigen::Vector3d& centroid_target, double angle_rad,
                        double offset, Rng& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  P.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix();
  P.topRightCorner<3, 1>() = centroid_target - P.topLeftCorner<3, 3>() * centroid_target + offset * dir;
  return P * T_gt;
}

}  // namespace posemotion::test
