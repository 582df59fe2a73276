#include "io/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "io/obj.hpp"
#include "io/ply.hpp"

namespace posemotion::io {

void validate_mesh(Mesh& mesh) {
  const Eigen::Index n = mesh.vertices.rows();
  if (n == 0) throw std::invalid_argument("vertices: mesh has no vertices");
  if (!mesh.vertices.allFinite()) {
    throw std::invalid_argument("vertices: contains NaN or infinite coordinates");
  }
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int32_t index = mesh.faces(f, k);
      if (index < 0 || index >= n) {
        std::ostringstream msg;
        msg << "faces: index " << index << " of face " << f << " is out of range [0, " << n << ")";
        throw std::invalid_argument(msg.str());
      }
    }
  }
  if (mesh.has_normals()) {
    if (mesh.normals.rows() != n) {
      std::ostringstream msg;
      msg << "normals: expected " << n << " rows (one per vertex), got " << mesh.normals.rows();
      throw std::invalid_argument(msg.str());
    }
    if (!mesh.normals.allFinite()) throw std::invalid_argument("normals: contains NaN or infinite entries");
    for (Eigen::Index i = 0; i < n; ++i) {
      const double length = mesh.normals.row(i).norm();
      // A zero normal means "unknown" (exporters write them for degenerate or unused
      // vertices): it stays zero and the renderer falls back to the face normal. A normal
      // already of unit length to rounding is kept as it is, so that a mesh built from
      // another's arrays (a pickled mesh) gets its normals bit for bit: dividing by a length
      // of 1 +- 1 ulp would move them by an ulp.
      if (length <= 1e-12) mesh.normals.row(i).setZero();
      else if (std::abs(length - 1.0) > 4 * std::numeric_limits<double>::epsilon()) mesh.normals.row(i) /= length;
    }
  }
  if (mesh.has_colors() && mesh.colors.rows() != n) {
    std::ostringstream msg;
    msg << "colors: expected " << n << " rows (one per vertex), got " << mesh.colors.rows();
    throw std::invalid_argument(msg.str());
  }
}

double mesh_diameter(const Vertices& vertices) {
  const Eigen::Index n = vertices.rows();
  if (n < 2) return 0.0;
  const Eigen::RowVector3d centre = 0.5 * (vertices.colwise().minCoeff() + vertices.colwise().maxCoeff());
  std::vector<double> radius(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) radius[static_cast<size_t>(i)] = (vertices.row(i) - centre).norm();
  std::vector<Eigen::Index> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return radius[static_cast<size_t>(a)] > radius[static_cast<size_t>(b)] ||
           (radius[static_cast<size_t>(a)] == radius[static_cast<size_t>(b)] && a < b);
  });
  // Lower bound from two farthest-point sweeps, so that pruning starts tight.
  auto farthest = [&](Eigen::Index from, double& dist2) {
    Eigen::Index best = from;
    dist2 = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d2 = (vertices.row(i) - vertices.row(from)).squaredNorm();
      if (d2 > dist2) {
        dist2 = d2;
        best = i;
      }
    }
    return best;
  };
  double best2 = 0.0;
  Eigen::Index a = farthest(order[0], best2);
  double d2 = 0.0;
  farthest(a, d2);
  best2 = std::max(best2, d2);
  double best = std::sqrt(best2);
  for (size_t i = 0; i < order.size(); ++i) {
    const double ri = radius[order[i]];
    if (2.0 * ri <= best) break;  // every later pair is shorter than ri + rj <= 2 ri
    const auto pi = vertices.row(order[i]);
    for (size_t j = i + 1; j < order.size(); ++j) {
      if (ri + radius[order[j]] <= best) break;
      const double dd = (vertices.row(order[j]) - pi).squaredNorm();
      if (dd > best2) {
        best2 = dd;
        best = std::sqrt(dd);
      }
    }
  }
  return best;
}

bool is_closed_oriented(const Mesh& mesh) {
  const Eigen::Index n = mesh.vertices.rows();
  if (mesh.faces.rows() == 0) return false;
  // Weld: canonical id = first vertex (in lexicographic order) with the same position.
  std::vector<int32_t> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](int32_t a, int32_t b) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.vertices(a, k) != mesh.vertices(b, k)) return mesh.vertices(a, k) < mesh.vertices(b, k);
    }
    return false;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<int32_t> weld(static_cast<size_t>(n));
  for (size_t i = 0; i < order.size(); ++i) {
    weld[static_cast<size_t>(order[i])] =
        (i > 0 && !less(order[i - 1], order[i])) ? weld[static_cast<size_t>(order[i - 1])] : order[i];
  }
  std::vector<uint64_t> edges;
  edges.reserve(static_cast<size_t>(3 * mesh.faces.rows()));
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    uint32_t v[3];
    for (int k = 0; k < 3; ++k) v[k] = static_cast<uint32_t>(weld[static_cast<size_t>(mesh.faces(f, k))]);
    if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) return false;
    for (int k = 0; k < 3; ++k) edges.push_back((uint64_t{v[k]} << 32) | v[(k + 1) % 3]);
  }
  std::sort(edges.begin(), edges.end());
  if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return false;  // non-manifold
  for (uint64_t e : edges) {
    const uint64_t reverse = (e << 32) | (e >> 32);
    if (!std::binary_search(edges.begin(), edges.end(), reverse)) return false;  // open or flipped
  }
  return true;
}

double signed_volume(const Mesh& mesh) {
  double six_v = 0.0;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0));
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1));
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2));
    six_v += a.dot(b.cross(c));
  }
  return six_v / 6.0;
}

Mesh load_mesh(const std::string& path, double scale) {
  if (!(std::isfinite(scale) && scale > 0.0)) {
    std::ostringstream msg;
    msg << "scale: must be a finite positive number, got " << scale;
    throw std::invalid_argument(msg.str());
  }
  std::string ext;
  const auto dot = path.find_last_of('.');
  if (dot != std::string::npos) ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "ply") return read_ply(path, scale);
  if (ext == "obj") return read_obj(path, scale);
  throw std::invalid_argument(path + ": unknown mesh format (expected a .ply or .obj file)");
}

}  // namespace posemotion::io
