#pragma once
// Triangle meshes: the in-memory form shared by the mesh readers and the renderer.
//
// Units are explicit: readers take a `scale` that multiplies every coordinate (the
// bundled BOP / CAD models are in millimetres, so Mesh::load(path, 0.001) gives metres,
// posemotion's unit). Normals are unit vectors (normalised on construction) or zero
// where unknown (the renderer then uses the face normal), colours
// are 8-bit RGB per vertex. A mesh without normals or colours has 0-row matrices.
#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace posemotion::io {

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Faces = Eigen::Matrix<int32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Normals = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Colors = Eigen::Matrix<uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct Mesh {
  Vertices vertices;  // (N, 3), metres after the reader's scale
  Faces faces;        // (M, 3) vertex indices, triangles
  Normals normals;    // (N, 3) unit vectors, or 0 rows
  Colors colors;      // (N, 3) RGB, or 0 rows

  bool has_normals() const { return normals.rows() > 0; }
  bool has_colors() const { return colors.rows() > 0; }
};

// Checks sizes, finiteness and face indices; throws std::invalid_argument whose
// message starts with the offending argument ("faces: index 12 out of range ...").
// Normals are normalised in place; zero normals (unknown) stay zero.
void validate_mesh(Mesh& mesh);

// Largest distance between two vertices (exact), in the vertices' unit.
// Pruned search: a pair (i, j) can only beat the best distance so far if
// |p_i - c| + |p_j - c| exceeds it (c the bounding-box centre), so with points sorted
// by |p - c| most pairs are never visited.
double mesh_diameter(const Vertices& vertices);

// True when the surface is closed and consistently oriented: after welding vertices
// with identical coordinates, every directed edge (a, b) occurs exactly once and so
// does its reverse (b, a), and no face is degenerate. (Such a surface bounds a volume;
// rays from outside enter it through a front face first.)
bool is_closed_oriented(const Mesh& mesh);

// Signed enclosed volume (divergence theorem over the faces); positive when a closed
// mesh's faces wind counter-clockwise seen from outside (normals pointing out).
double signed_volume(const Mesh& mesh);

// Reads a mesh, choosing the format by extension (.ply or .obj, case-insensitive),
// multiplies coordinates by `scale` (> 0) and validates it. Errors (missing file,
// corrupt or truncated content) throw std::invalid_argument naming the file.
Mesh load_mesh(const std::string& path, double scale = 1.0);

}  // namespace posemotion::io
