#pragma once
// Wavefront OBJ reading: `v x y z [w]` (or `v x y z r g b` with colours in [0, 1]),
// `vn`, and `f` with the forms v, v/vt, v/vt/vn and v//vn, 1-based or negative
// (relative) indices; polygons are triangulated as fans. Other statements (vt, o, g,
// s, usemtl, mtllib, l, p) are ignored. When every face corner names a normal,
// vertices are split by (position, normal) pair so that each keeps its own normal;
// otherwise normals are dropped.
#include <string>

#include "io/mesh.hpp"

namespace posemotion::io {

Mesh parse_obj(const std::string& text, const std::string& name, double scale = 1.0);
Mesh read_obj(const std::string& path, double scale = 1.0);

}  // namespace posemotion::io
