#pragma once
// The pose tests' object: a closed cube of side 0.1 m centred on its origin, one vertex colour.
#include <cstdint>

#include "io/mesh.hpp"

namespace posemotion::test {

inline io::Mesh colored_cube(uint8_t r, uint8_t g, uint8_t b) {
  io::Mesh m;
  m.vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    m.vertices.row(i) << (i & 1 ? 0.05 : -0.05), (i & 2 ? 0.05 : -0.05), (i & 4 ? 0.05 : -0.05);
  m.faces.resize(12, 3);
  m.faces << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  m.colors.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.colors.row(i) << r, g, b;
  return m;
}

}  // namespace posemotion::test
