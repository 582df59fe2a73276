// Seeded fuzzing of the readers: truncations and bit flips of real files must either
// parse into a valid mesh or throw std::invalid_argument naming the file, never crash
// (run under ASan/UBSan by `make sanitize`). Cases: POSEMOTION_PROPERTY_CASES (default 300).
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>

#include "io/mesh.hpp"
#include "io/obj.hpp"
#include "io/ply.hpp"

using namespace posemotion::io;

namespace {
int cases() {
  const char* env = std::getenv("POSEMOTION_PROPERTY_CASES");
  return env ? std::max(1, std::atoi(env)) : 300;
}

Mesh small_mesh() {
  Mesh m;
  m.vertices.resize(6, 3);
  m.vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 1, 0.2, 0.1, 0.3;
  m.faces.resize(5, 3);
  m.faces << 0, 1, 2, 0, 2, 3, 0, 1, 4, 1, 2, 4, 2, 3, 5;
  m.normals = m.vertices.rowwise() + Eigen::RowVector3d(0.1, 0.1, 0.1);
  m.colors = Colors::Constant(6, 3, 77);
  validate_mesh(m);
  return m;
}

template <typename Parse>
void fuzz(const std::string& original, const std::string& name, Parse parse, uint32_t seed) {
  std::mt19937 rng(seed);
  int parsed = 0, rejected = 0;
  for (int c = 0; c < cases(); ++c) {
    std::string bytes = original;
    const int kind = static_cast<int>(rng() % 3);
    if (kind == 0) {
      bytes.resize(rng() % bytes.size());
    } else {
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips; ++k) bytes[rng() % bytes.size()] ^= static_cast<char>(1u << (rng() % 8));
      if (kind == 2) bytes.resize(bytes.size() - rng() % (bytes.size() / 4 + 1));
    }
    try {
      Mesh m = parse(bytes, name);
      validate_mesh(m);  // whatever parses must be a valid mesh
      ++parsed;
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(name + ":", 0), 0u) << msg;
      for (unsigned char c : msg) ASSERT_TRUE(c >= 0x20 && c < 0x7f) << msg;  // valid UTF-8 for Python
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_EQ(parsed + rejected, cases());
}
}  // namespace

TEST(Fuzz, PlyBinaryLittleEndian) {
  fuzz(
      format_ply(small_mesh(), PlyFormat::kBinaryLittleEndian), "le.ply",
      [](const std::string& b, const std::string& n) { return parse_ply(b, n); }, 1);
}
TEST(Fuzz, PlyBinaryBigEndian) {
  fuzz(
      format_ply(small_mesh(), PlyFormat::kBinaryBigEndian), "be.ply",
      [](const std::string& b, const std::string& n) { return parse_ply(b, n); }, 2);
}
TEST(Fuzz, PlyAscii) {
  fuzz(
      format_ply(small_mesh(), PlyFormat::kAscii), "a.ply",
      [](const std::string& b, const std::string& n) { return parse_ply(b, n); }, 3);
}
TEST(Fuzz, Obj) {
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\nf 1/1/1 2/1/1 3/1/1\nf -4//1 -2//1 -1//1\n";
  fuzz(
      text, "f.obj", [](const std::string& b, const std::string& n) { return parse_obj(b, n); }, 4);
}
