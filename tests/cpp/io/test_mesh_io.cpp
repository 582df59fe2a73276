// PLY and OBJ reading: formats, properties, units, triangulation and clear errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <stdexcept>
#include <string>

#include "io/mesh.hpp"
#include "io/obj.hpp"
#include "io/ply.hpp"

using namespace posemotion::io;

namespace {
std::string data_path(const std::string& rel) { return std::string(POSEMOTION_SOURCE_DIR) + "/" + rel; }

Mesh quad_mesh() {  // a unit square as two triangles with normals and colours
  Mesh m;
  m.vertices.resize(4, 3);
  m.vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  m.faces.resize(2, 3);
  m.faces << 0, 1, 2, 0, 2, 3;
  m.normals.resize(4, 3);
  m.normals << 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1;
  m.colors.resize(4, 3);
  m.colors << 255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30;
  return m;
}

template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no error>";
}
}  // namespace

TEST(Ply, RoundTripAllThreeEncodings) {
  const Mesh m = quad_mesh();
  for (auto fmt : {PlyFormat::kAscii, PlyFormat::kBinaryLittleEndian, PlyFormat::kBinaryBigEndian}) {
    const Mesh r = parse_ply(format_ply(m, fmt, 0.001), "mem.ply", 0.001);
    ASSERT_EQ(r.vertices.rows(), 4);
    EXPECT_LT((r.vertices - m.vertices).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(r.faces, m.faces);
    ASSERT_TRUE(r.has_normals());
    EXPECT_LT((r.normals - m.normals).cwiseAbs().maxCoeff(), 1e-7);
    ASSERT_TRUE(r.has_colors());
    EXPECT_EQ(r.colors, m.colors);
  }
}

TEST(Ply, PolygonsAreTriangulatedAndExtraPropertiesSkipped) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment a quad and a pentagon\r\n"
      "element vertex 5\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\n"
      "property float confidence\r\nproperty uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\n"
      "property uchar alpha\r\n"
      "element face 2\r\nproperty uchar flags\r\nproperty list uint8 int32 vertex_index\r\n"
      "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nend_header\r\n"
      "0 0 0 0.5 1 2 3 255\r\n1 0 0 0.5 1 2 3 255\r\n1 1 0 0.5 1 2 3 255\r\n0 1 0 0.5 1 2 3 255\r\n"
      "0.5 2 0 0.5 1 2 3 255\r\n"
      "7 4 0 1 2 3\r\n7 5 0 1 2 4 3\r\n0 1\r\n";
  const Mesh m = parse_ply(text, "poly.ply", 2.0);
  EXPECT_EQ(m.faces.rows(), 2 + 3);
  EXPECT_FALSE(m.has_normals());
  ASSERT_TRUE(m.has_colors());
  EXPECT_EQ(int(m.colors(4, 2)), 3);
  EXPECT_DOUBLE_EQ(m.vertices(4, 1), 4.0);  // scale applied
  EXPECT_EQ(m.faces(1, 0), 0);
  EXPECT_EQ(m.faces(1, 1), 2);
  EXPECT_EQ(m.faces(1, 2), 3);
}

TEST(Ply, BundledBopModelIsReadInMetres) {
  const Mesh m = load_mesh(data_path("tests/data/lmo_sample/models/obj_000001.ply"), 0.001);
  EXPECT_EQ(m.vertices.rows(), 5841);
  EXPECT_EQ(m.faces.rows(), 11678);
  EXPECT_TRUE(m.has_normals());
  EXPECT_TRUE(m.has_colors());
  // models_info.json: min_x -37.9343 mm, size_x 75.8686 mm.
  EXPECT_NEAR(m.vertices.col(0).minCoeff(), -0.0379343, 1e-6);
  EXPECT_NEAR(m.vertices.col(0).maxCoeff() - m.vertices.col(0).minCoeff(), 0.0758686, 1e-6);
}

TEST(Ply, BearingModelWithUintIndices) {
  const Mesh m = load_mesh(data_path("python/posemotion/data/bearing_rgbd/lagergehaeuse.ply"), 0.001);
  EXPECT_EQ(m.vertices.rows(), 14136);
  EXPECT_EQ(m.faces.rows(), 4712);
  EXPECT_TRUE(m.has_normals());
  EXPECT_FALSE(m.has_colors());
}

TEST(Mesh, DiameterMatchesBopModelsInfo) {
  // Diameters from tests/data/lmo_sample/models/models_info.json (millimetres).
  const std::pair<const char*, double> cases[] = {
      {"obj_000001.ply", 102.099}, {"obj_000005.ply", 201.404}, {"obj_000008.ply", 261.472}};
  for (const auto& [file, diameter_mm] : cases) {
    const Mesh m = load_mesh(data_path(std::string("tests/data/lmo_sample/models/") + file), 0.001);
    EXPECT_NEAR(mesh_diameter(m.vertices), diameter_mm * 1e-3, diameter_mm * 1e-5) << file;
  }
}

TEST(Mesh, DiameterEqualsBruteForce) {
  srand(7);
  Vertices v(500, 3);
  for (int i = 0; i < 500; ++i)
    for (int k = 0; k < 3; ++k) v(i, k) = (rand() % 20001) / 10000.0 - 1.0 + (k == 2 ? 0.3 * v(i, 0) : 0.0);
  double brute = 0.0;
  for (int i = 0; i < 500; ++i)
    for (int j = i + 1; j < 500; ++j) brute = std::max(brute, (v.row(i) - v.row(j)).norm());
  EXPECT_DOUBLE_EQ(mesh_diameter(v), brute);
}

TEST(Obj, FaceFormsNegativeIndicesAndNormalSplitting) {
  const std::string text =
      "# square\nmtllib x.mtl\no sq\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvn 0 0 1\nvn 0 0 -1\n"
      "f 1//1 2//1 3//1\nf -4/1/2 -2/1/2 -1/1/2\n";
  const Mesh m = parse_obj(text, "sq.obj");
  EXPECT_EQ(m.faces.rows(), 2);
  // vertex 1 (index 0) and 3 (index 2) appear with two normals: split -> 3 + 3 vertices
  EXPECT_EQ(m.vertices.rows(), 6);
  ASSERT_TRUE(m.has_normals());
  EXPECT_DOUBLE_EQ(m.normals(m.faces(0, 0), 2), 1.0);
  EXPECT_DOUBLE_EQ(m.normals(m.faces(1, 0), 2), -1.0);
  EXPECT_DOUBLE_EQ(m.vertices(m.faces(1, 2), 1), 1.0);
}

TEST(Obj, PlainFacesPolygonAndColours) {
  const std::string text = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 1\nf 1 2 3 4\nf 1/1 3/1 4/1\n";
  const Mesh m = parse_obj(text, "c.obj", 0.5);
  EXPECT_EQ(m.vertices.rows(), 4);
  EXPECT_EQ(m.faces.rows(), 3);
  EXPECT_FALSE(m.has_normals());
  ASSERT_TRUE(m.has_colors());
  EXPECT_EQ(int(m.colors(3, 0)), 255);
  EXPECT_DOUBLE_EQ(m.vertices(2, 0), 0.5);
}

TEST(Errors, NameTheFileAndTheProblem) {
  EXPECT_NE(error_of([] { load_mesh("/nonexistent/x.ply"); }).find("/nonexistent/x.ply: no such file"),
            std::string::npos);
  EXPECT_NE(error_of([] { load_mesh("model.stl"); }).find("unknown mesh format"), std::string::npos);
  EXPECT_NE(error_of([] { load_mesh(data_path("tests/data/lmo_sample/models/obj_000001.ply"), -1.0); }).find("scale"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_ply("plx\n", "a.ply"); }).find("a.ply: not a PLY file"), std::string::npos);
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  EXPECT_NE(error_of([&] {
              parse_ply(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "b.ply");
            }).find("b.ply: face 0 refers to vertex 7"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_ply(head + "0 0 0\n1 0 0\n0 1", "c.ply"); }).find("c.ply: file is truncated"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_ply(head + "0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n", "d.ply"); }).find("bad number 'x'"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              parse_ply(head + "0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n", "e.ply");
            }).find("e.ply: vertices: contains NaN"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_ply(head.substr(0, 60), "f.ply"); }).find("no end_header"), std::string::npos);
  EXPECT_NE(
      error_of([] { parse_obj("v 0 0 0\nf 1 2 3\n", "g.obj"); }).find("g.obj: line 2: vertex index 2 out of range"),
      std::string::npos);
  EXPECT_NE(error_of([] { parse_obj("v 0 0\n", "h.obj"); }).find("h.obj: line 1"), std::string::npos);
  EXPECT_NE(error_of([] { parse_obj("# nothing\n", "i.obj"); }).find("no vertices"), std::string::npos);
}

TEST(Errors, HugeDeclaredCountIsRejectedWithoutAllocating) {
  const std::string text =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n0123456789";
  EXPECT_NE(error_of([&] { parse_ply(text, "big.ply"); }).find("declares 4000000000 entries"), std::string::npos);
}

TEST(Mesh, ClosedOrientedDetectionAndVolume) {
  Mesh cube;
  cube.vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i) cube.vertices.row(i) << (i & 1 ? 0.5 : -0.5), (i & 2 ? 0.5 : -0.5), (i & 4 ? 0.5 : -0.5);
  cube.faces.resize(12, 3);
  cube.faces << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7,
      5;
  EXPECT_TRUE(is_closed_oriented(cube));
  EXPECT_NEAR(signed_volume(cube), 1.0, 1e-12);
  Mesh flipped = cube;
  std::swap(flipped.faces(3, 1), flipped.faces(3, 2));
  EXPECT_FALSE(is_closed_oriented(flipped));
  Mesh open = cube;
  open.faces.conservativeResize(11, 3);
  EXPECT_FALSE(is_closed_oriented(open));
  // A triangle soup (every face with its own vertices) is welded by position.
  Mesh soup;
  soup.vertices.resize(36, 3);
  soup.faces.resize(12, 3);
  for (int f = 0; f < 12; ++f)
    for (int k = 0; k < 3; ++k) {
      soup.vertices.row(3 * f + k) = cube.vertices.row(cube.faces(f, k));
      soup.faces(f, k) = 3 * f + k;
    }
  EXPECT_TRUE(is_closed_oriented(soup));
  // Real models: the ape is closed; the egg box (obj 5) has open seams.
  EXPECT_TRUE(is_closed_oriented(load_mesh(data_path("tests/data/lmo_sample/models/obj_000001.ply"))));
  EXPECT_FALSE(is_closed_oriented(load_mesh(data_path("tests/data/lmo_sample/models/obj_000005.ply"))));
  EXPECT_TRUE(is_closed_oriented(load_mesh(data_path("python/posemotion/data/bearing_rgbd/lagergehaeuse.ply"))));
}

TEST(Errors, FileBytesInMessagesAreEscapedToPrintableAscii) {
  const std::string msg =
      error_of([] { parse_ply(std::string("ply\nformat ascii 1.0\nel\xe5ment vertex 1\nend_header\n"), "x.ply"); });
  EXPECT_NE(msg.find("unknown header keyword 'el\\xe5ment'"), std::string::npos) << msg;
  for (unsigned char c : msg) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << msg;
  const std::string obj = error_of([] { parse_obj(std::string("v 0 0 \x01\x02\n"), "y.obj"); });
  EXPECT_NE(obj.find("bad number '\\x01\\x02'"), std::string::npos) << obj;
}
