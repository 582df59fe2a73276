#include "io/mesh_simplify.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace posemotion::io {
namespace {

// A cube of the grid, packed into 64 bits (21 bits per axis; cubes are counted from the
// bounding box's minimum corner, so indices are non-negative).
uint64_t cube_key(const Eigen::Vector3d& p, const Eigen::Vector3d& origin, double cell) {
  const Eigen::Vector3d q = ((p - origin) / cell).array().floor();
  return (static_cast<uint64_t>(q.x()) << 42) | (static_cast<uint64_t>(q.y()) << 21) | static_cast<uint64_t>(q.z());
}

// A face with its vertices rotated so the smallest index comes first: the same triangle with
// the same winding gives the same key, the opposite winding another.
struct FaceKey {
  int32_t a, b, c;
  bool operator==(const FaceKey& o) const { return a == o.a && b == o.b && c == o.c; }
};
struct FaceKeyHash {
  size_t operator()(const FaceKey& f) const {
    uint64_t h = static_cast<uint32_t>(f.a);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<uint32_t>(f.b);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<uint32_t>(f.c);
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

FaceKey canonical(int32_t a, int32_t b, int32_t c) {
  if (b < a && b < c) return {b, c, a};
  if (c < a && c < b) return {c, a, b};
  return {a, b, c};
}

}  // namespace

Mesh cluster_vertices(const Mesh& mesh, double cell) {
  if (!std::isfinite(cell) || !(cell > 0.0)) {
    std::ostringstream msg;
    msg << "cell: expected a positive finite cube side, got " << cell;
    throw std::invalid_argument(msg.str());
  }
  const Eigen::Index n = mesh.vertices.rows();
  if (n == 0 || mesh.faces.rows() == 0) return Mesh{};
  const Eigen::Vector3d origin = mesh.vertices.colwise().minCoeff().transpose();
  const Eigen::Vector3d extent = mesh.vertices.colwise().maxCoeff().transpose() - origin;
  if (extent.maxCoeff() / cell >= static_cast<double>(1 << 20)) {
    std::ostringstream msg;
    msg << "cell: " << cell << " is too small for a mesh " << extent.maxCoeff() << " across (over 2^20 cubes per axis)";
    throw std::invalid_argument(msg.str());
  }
  // Only vertices some face uses take part (a stray vertex must not pull a cluster's mean).
  std::vector<uint8_t> used(static_cast<size_t>(n), 0);
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) used[static_cast<size_t>(mesh.faces(f, k))] = 1;

  std::unordered_map<uint64_t, int32_t> cluster_of_cube;
  std::vector<int32_t> cluster(static_cast<size_t>(n), -1);
  std::vector<Eigen::Vector3d> sum_p, sum_n;
  std::vector<std::array<double, 3>> sum_c;
  std::vector<int> count;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!used[static_cast<size_t>(i)]) continue;
    const Eigen::Vector3d p = mesh.vertices.row(i).transpose();
    const auto [it, fresh] = cluster_of_cube.emplace(cube_key(p, origin, cell), static_cast<int32_t>(count.size()));
    if (fresh) {
      sum_p.emplace_back(Eigen::Vector3d::Zero());
      sum_n.emplace_back(Eigen::Vector3d::Zero());
      sum_c.push_back({0.0, 0.0, 0.0});
      count.push_back(0);
    }
    const int32_t c = it->second;
    cluster[static_cast<size_t>(i)] = c;
    sum_p[static_cast<size_t>(c)] += p;
    if (mesh.has_normals()) sum_n[static_cast<size_t>(c)] += mesh.normals.row(i).transpose();
    if (mesh.has_colors())
      for (int k = 0; k < 3; ++k) sum_c[static_cast<size_t>(c)][static_cast<size_t>(k)] += mesh.colors(i, k);
    ++count[static_cast<size_t>(c)];
  }

  std::vector<FaceKey> faces;
  std::unordered_set<FaceKey, FaceKeyHash> seen;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    const int32_t a = cluster[static_cast<size_t>(mesh.faces(f, 0))];
    const int32_t b = cluster[static_cast<size_t>(mesh.faces(f, 1))];
    const int32_t c = cluster[static_cast<size_t>(mesh.faces(f, 2))];
    if (a == b || b == c || a == c) continue;
    const FaceKey key = canonical(a, b, c);
    if (seen.insert(key).second) faces.push_back(key);
  }

  // Keep only the clusters the surviving faces use, renumbered in first-use order.
  std::vector<int32_t> index(count.size(), -1);
  std::vector<int32_t> order;
  for (const FaceKey& f : faces)
    for (int32_t v : {f.a, f.b, f.c})
      if (index[static_cast<size_t>(v)] < 0) {
        index[static_cast<size_t>(v)] = static_cast<int32_t>(order.size());
        order.push_back(v);
      }
  Mesh out;
  const auto m = static_cast<Eigen::Index>(order.size());
  out.vertices.resize(m, 3);
  if (mesh.has_normals()) out.normals.resize(m, 3);
  if (mesh.has_colors()) out.colors.resize(m, 3);
  for (Eigen::Index j = 0; j < m; ++j) {
    const auto c = static_cast<size_t>(order[static_cast<size_t>(j)]);
    out.vertices.row(j) = (sum_p[c] / count[c]).transpose();
    if (mesh.has_normals()) {
      const double len = sum_n[c].norm();
      const Eigen::Vector3d normal = len > 1e-12 ? Eigen::Vector3d(sum_n[c] / len) : Eigen::Vector3d::Zero();
      out.normals.row(j) = normal.transpose();
    }
    if (mesh.has_colors())
      for (int k = 0; k < 3; ++k)
        out.colors(j, k) =
            static_cast<uint8_t>(std::lround(std::clamp(sum_c[c][static_cast<size_t>(k)] / count[c], 0.0, 255.0)));
  }
  out.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) {
    out.faces(static_cast<Eigen::Index>(f), 0) = index[static_cast<size_t>(faces[f].a)];
    out.faces(static_cast<Eigen::Index>(f), 1) = index[static_cast<size_t>(faces[f].b)];
    out.faces(static_cast<Eigen::Index>(f), 2) = index[static_cast<size_t>(faces[f].c)];
  }
  return out;
}

}  // namespace posemotion::io
