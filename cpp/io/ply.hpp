#pragma once
// PLY (Stanford polygon file format) reading and writing.
//
// Reads ascii, binary_little_endian and binary_big_endian files; vertex properties
// x y z (required), nx ny nz and red green blue (optional, alpha ignored; float colours
// in [0, 1] are scaled to 0..255), any other element or property is skipped; faces are
// the list property "vertex_indices" (or "vertex_index") with any integer count and
// index types, polygons triangulated as fans.
#include <string>

#include "io/mesh.hpp"

namespace posemotion::io {

// Parses PLY bytes; `name` (normally the path) appears in every error message.
Mesh parse_ply(const std::string& bytes, const std::string& name, double scale = 1.0);
Mesh read_ply(const std::string& path, double scale = 1.0);

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
// Writes vertices (float32), optional normals and colours and triangle faces
// (uchar count, int32 indices). Vertices are divided by `scale` (the inverse of the
// reader's scale, so write_ply(m, p, f, 0.001) writes millimetres).
void write_ply(const Mesh& mesh, const std::string& path, PlyFormat format, double scale = 1.0);
std::string format_ply(const Mesh& mesh, PlyFormat format, double scale = 1.0);

}  // namespace posemotion::io
