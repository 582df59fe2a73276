#include "icp/point_ops.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "geometry/camera.hpp"
#include "icp/kdtree.hpp"
#include "icp/threads.hpp"

namespace posemotion::icp {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void orient_towards(Eigen::Vector3d& n, const Eigen::Vector3d& p, const Eigen::Vector3d& viewpoint) {
  if (n.dot(viewpoint - p) < 0.0) n = -n;
}
}  // namespace

Points depth_to_points(const cv::Mat& depth, const Eigen::Matrix3d& K, double depth_scale, bool organized) {
  if (depth.empty() || depth.dims != 2 || depth.channels() != 1 ||
      (depth.depth() != CV_16U && depth.depth() != CV_32F)) {
    throw std::invalid_argument(
        "depth: expected a non-empty HxW uint16 (scaled by depth_scale) or "
        "float32 (metres) image");
  }
  geometry::validate_intrinsics(K, "K");
  if (!std::isfinite(depth_scale) || depth_scale <= 0.0)
    throw std::invalid_argument("depth_scale: must be a positive finite number of metres per unit");
  const int H = depth.rows, W = depth.cols;
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2), s = K(0, 1);
  Points out(organized ? static_cast<Eigen::Index>(H) * W : 0, 3);
  std::vector<Eigen::Vector3d> valid;
  if (!organized) valid.reserve(static_cast<size_t>(H) * W);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      double z =
          depth.depth() == CV_16U ? depth.at<uint16_t>(v, u) * depth_scale : static_cast<double>(depth.at<float>(v, u));
      const bool ok = std::isfinite(z) && z > 0.0;
      Eigen::Vector3d p(kNaN, kNaN, kNaN);
      if (ok) {
        const double y = (v - cy) * z / fy;
        p = Eigen::Vector3d((u - cx - s * (v - cy) / fy) * z / fx, y, z);
      }
      if (organized) out.row(static_cast<Eigen::Index>(v) * W + u) = p.transpose();
      else if (ok) valid.push_back(p);
    }
  }
  if (!organized) {
    out.resize(static_cast<Eigen::Index>(valid.size()), 3);
    for (size_t i = 0; i < valid.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = valid[i];
  }
  return out;
}

Eigen::Matrix3d centred_scatter(const Points& points, const std::vector<Eigen::Index>& idx) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (auto j : idx) mean += points.row(j).transpose();
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (auto j : idx) {
    const Eigen::Vector3d d = points.row(j).transpose() - mean;
    C.noalias() += d * d.transpose();
  }
  return C;
}

void for_each_neighbourhood_scatter(const Points& points, const KdTree& tree, int k, int num_threads,
                                    const std::function<void(Eigen::Index, const Eigen::Matrix3d&)>& fn) {
  const Eigen::Index n = points.rows();
  const int threads = resolve_threads(num_threads);
#pragma omp parallel num_threads(threads)
  {
    std::vector<Eigen::Index> idx;
    std::vector<double> d2;
#pragma omp for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) {
      tree.knn(points.row(i).transpose(), k, idx, d2);
      fn(i, centred_scatter(points, idx));
    }
  }
}

Points estimate_normals_knn(const Points& points, int k, const Eigen::Vector3d& viewpoint, int num_threads) {
  if (k < 3) throw std::invalid_argument("k: need at least 3 neighbours for a plane, got " + std::to_string(k));
  if (points.rows() < 3)
    throw std::invalid_argument("points: need at least 3 points to estimate normals, got " +
                                std::to_string(points.rows()));
  require_finite(points, "points");
  if (!viewpoint.allFinite()) throw std::invalid_argument("viewpoint: must be finite");
  const KdTree tree(points);
  Points normals(points.rows(), 3);
  for_each_neighbourhood_scatter(points, tree, k, num_threads, [&](Eigen::Index i, const Eigen::Matrix3d& C) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(C);
    Eigen::Vector3d nrm = es.eigenvectors().col(0);  // smallest eigenvalue first
    if (!nrm.allFinite() || nrm.norm() < 0.5) {
      nrm = Eigen::Vector3d(kNaN, kNaN, kNaN);
    } else {
      nrm.normalize();
      orient_towards(nrm, points.row(i).transpose(), viewpoint);
    }
    normals.row(i) = nrm.transpose();
  });
  return normals;
}

Points estimate_normals_organized(const Points& organized, int height, int width, const Eigen::Vector3d& viewpoint,
                                  double max_depth_jump) {
  if (height <= 0 || width <= 0 || organized.rows() != static_cast<Eigen::Index>(height) * width) {
    throw std::invalid_argument("points: organized cloud must have height * width rows");
  }
  if (!(max_depth_jump > 0.0)) throw std::invalid_argument("max_depth_jump: must be positive (metres)");
  Points normals = Points::Constant(organized.rows(), 3, kNaN);
  auto at = [&](int v, int u) -> Eigen::Vector3d {
    return organized.row(static_cast<Eigen::Index>(v) * width + u).transpose();
  };
  for (int v = 1; v + 1 < height; ++v) {
    for (int u = 1; u + 1 < width; ++u) {
      const Eigen::Vector3d c = at(v, u), l = at(v, u - 1), r = at(v, u + 1), t = at(v - 1, u), b = at(v + 1, u);
      if (!c.allFinite() || !l.allFinite() || !r.allFinite() || !t.allFinite() || !b.allFinite()) continue;
      if (std::abs(r.z() - l.z()) > max_depth_jump || std::abs(b.z() - t.z()) > max_depth_jump) continue;
      Eigen::Vector3d nrm = (r - l).cross(b - t);
      const double len = nrm.norm();
      if (!(len > 0.0)) continue;
      nrm /= len;
      orient_towards(nrm, c, viewpoint);
      normals.row(static_cast<Eigen::Index>(v) * width + u) = nrm.transpose();
    }
  }
  return normals;
}

Points voxel_downsample(const Points& points, double voxel_size, const Points* normals, Points* out_normals) {
  if (!std::isfinite(voxel_size) || voxel_size <= 0.0)
    throw std::invalid_argument("voxel_size: must be a positive finite length (metres)");
  require_finite(points, "points");
  const bool with_normals = normals != nullptr && out_normals != nullptr;
  if (with_normals && normals->rows() != points.rows())
    throw std::invalid_argument("normals: expected one normal per point");
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
    int count = 0;
  };
  // Voxel key: three 21-bit signed cell indices packed in 64 bits.
  auto key_of = [voxel_size](const Eigen::Vector3d& p) -> uint64_t {
    uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const double c = std::floor(p[a] / voxel_size);
      if (std::abs(c) >= (1 << 20)) throw std::invalid_argument("voxel_size: too small for the extent of the points");
      key = (key << 21) | (static_cast<uint64_t>(static_cast<int64_t>(c) + (1 << 20)) & 0x1FFFFF);
    }
    return key;
  };
  std::unordered_map<uint64_t, size_t> slot;
  slot.reserve(static_cast<size_t>(points.rows()));
  std::vector<Cell> cells;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d p = points.row(i).transpose();
    auto [it, inserted] = slot.emplace(key_of(p), cells.size());
    if (inserted) cells.emplace_back();
    Cell& cell = cells[it->second];
    cell.sum += p;
    if (with_normals && normals->row(i).allFinite()) cell.nsum += normals->row(i).transpose();
    ++cell.count;
  }
  Points out(static_cast<Eigen::Index>(cells.size()), 3);
  if (with_normals) out_normals->resize(out.rows(), 3);
  for (size_t c = 0; c < cells.size(); ++c) {
    const auto r = static_cast<Eigen::Index>(c);
    out.row(r) = (cells[c].sum / cells[c].count).transpose();
    if (with_normals) {
      const double len = cells[c].nsum.norm();
      out_normals->row(r) = len > 0.0 ? (cells[c].nsum / len).transpose() : Eigen::RowVector3d(kNaN, kNaN, kNaN);
    }
  }
  return out;
}

}  // namespace posemotion::icp
