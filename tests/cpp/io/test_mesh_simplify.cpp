// Vertex clustering: the displacement bound, what merges, what vanishes, and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "io/mesh.hpp"
#include "io/mesh_simplify.hpp"

using namespace posemotion::io;

namespace {
std::string model(int id) {
  char name[64];
  std::snprintf(name, sizeof name, "/tests/data/lmo_sample/models/obj_%06d.ply", id);
  return std::string(POSEMOTION_SOURCE_DIR) + name;
}

// Distance from p to the nearest original vertex (brute force).
double nearest_vertex(const Mesh& m, const Eigen::Vector3d& p) {
  return std::sqrt((m.vertices.rowwise() - p.transpose()).rowwise().squaredNorm().minCoeff());
}
}  // namespace

TEST(ClusterVertices, EveryOutputVertexIsAMeanWithinOneCubeDiagonalOfTheInput) {
  for (int id : {1, 5, 12}) {
    const Mesh m = load_mesh(model(id), 0.001);
    const double cell = 0.004;
    const Mesh s = cluster_vertices(m, cell);
    validate_mesh(const_cast<Mesh&>(s));
    ASSERT_GT(s.faces.rows(), 100) << id;
    EXPECT_LT(s.faces.rows(), m.faces.rows() / 3) << id;
    EXPECT_EQ(s.colors.rows(), s.vertices.rows());
    EXPECT_EQ(s.normals.rows(), s.vertices.rows());
    // A mean of points of one cube lies in that cube, within sqrt(3) cell of any of them.
    for (Eigen::Index i = 0; i < s.vertices.rows(); i += 7)
      EXPECT_LE(nearest_vertex(m, s.vertices.row(i).transpose()), std::sqrt(3.0) * cell) << id;
    EXPECT_NEAR(mesh_diameter(s.vertices), mesh_diameter(m.vertices), 2.0 * std::sqrt(3.0) * cell) << id;
    for (Eigen::Index i = 0; i < s.normals.rows(); ++i) {
      const double n = s.normals.row(i).norm();
      EXPECT_TRUE(std::abs(n - 1.0) < 1e-9 || n == 0.0);
    }
  }
}

TEST(ClusterVertices, ACellSmallerThanTheSpacingKeepsTheMeshAndMergesNothing) {
  Mesh quad;
  quad.vertices.resize(5, 3);
  quad.vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 5, 5, 5;  // the last vertex is unused
  quad.faces.resize(2, 3);
  quad.faces << 0, 1, 2, 0, 2, 3;
  quad.colors.resize(5, 3);
  quad.colors << 255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30, 1, 1, 1;
  const Mesh s = cluster_vertices(quad, 0.1);
  ASSERT_EQ(s.vertices.rows(), 4);  // the unused vertex is gone
  ASSERT_EQ(s.faces.rows(), 2);
  EXPECT_FALSE(s.has_normals());
  for (Eigen::Index f = 0; f < 2; ++f)
    for (int k = 0; k < 3; ++k) {
      const auto j = s.faces(f, k);
      const auto i = quad.faces(f, k);
      EXPECT_EQ(s.vertices.row(j), quad.vertices.row(i));
      EXPECT_EQ(s.colors.row(j), quad.colors.row(i));
    }
}

TEST(ClusterVertices, MergedVerticesAverageAndCollapsedOrRepeatedFacesVanish) {
  Mesh m;
  m.vertices.resize(5, 3);
  // 0 and 1 share a cube of side 1 ([0,1)^3); 2, 3, 4 each have their own.
  m.vertices << 0.1, 0.1, 0.1, 0.3, 0.5, 0.1, 2.5, 0.5, 0.5, 0.5, 2.5, 0.5, 2.5, 2.5, 0.5;
  m.faces.resize(4, 3);
  m.faces << 0, 1, 2,  // collapses (0 and 1 merge)
      0, 2, 3,         // kept
      1, 2, 3,         // the same face as the one before after the merge: dropped
      3, 2, 0;         // the opposite winding: kept
  m.colors.resize(5, 3);
  m.colors << 0, 0, 0, 100, 51, 255, 7, 7, 7, 8, 8, 8, 9, 9, 9;
  const Mesh s = cluster_vertices(m, 1.0);
  ASSERT_EQ(s.faces.rows(), 2);
  ASSERT_EQ(s.vertices.rows(), 3);
  const Eigen::Index merged = s.faces(0, 0);
  EXPECT_TRUE(s.vertices.row(merged).isApprox(Eigen::RowVector3d(0.2, 0.3, 0.1)));
  EXPECT_EQ(s.colors(merged, 0), 50);
  EXPECT_EQ(s.colors(merged, 1), 26);  // 25.5 rounds away from zero
  EXPECT_EQ(s.colors(merged, 2), 128);
  // The two kept faces wind opposite ways over the same vertices.
  EXPECT_EQ(s.faces(1, 0), s.faces(0, 0));
  EXPECT_EQ(s.faces(1, 1), s.faces(0, 2));
  EXPECT_EQ(s.faces(1, 2), s.faces(0, 1));
}

TEST(ClusterVertices, BadCellsAreRefusedNamingTheArgument) {
  const Mesh m = load_mesh(model(1), 0.001);
  for (double cell : {0.0, -1.0, std::nan(""), HUGE_VAL, 1e-12}) {
    try {
      cluster_vertices(m, cell);
      ADD_FAILURE() << "no error for cell " << cell;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cell: ", 0), 0u) << e.what();
    }
  }
  EXPECT_EQ(cluster_vertices(Mesh{}, 0.01).faces.rows(), 0);
}
