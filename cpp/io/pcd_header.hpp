#pragma once
// A check of a PCD file (PCL's point cloud format, versions 0.5-0.7) before PCL reads it.
// PCL's reader trusts the header: an empty file, random bytes, sizes that do not match the
// types or a data section shorter than the header promises crash it or make it read past the
// buffer. check_pcd parses the header itself and checks it against the data length, so PCL
// only ever sees files whose layout is consistent. It needs no PCL.
#include <cstddef>
#include <string>
#include <vector>

namespace posemotion::io {

struct PcdField {
  std::string name;
  char type = 'F';  // 'F' float, 'I' signed, 'U' unsigned integer
  int size = 4;     // bytes per element: 1, 2, 4 or 8
  int count = 1;    // elements per point
};

struct PcdHeader {
  std::vector<PcdField> fields;
  size_t width = 0, height = 0, points = 0;
  std::string data;        // "ascii", "binary" or "binary_compressed"
  size_t data_offset = 0;  // byte where the data section starts
  size_t point_bytes = 0;  // sum of size * count over the fields
};

// Parses and checks `bytes` (the whole file); throws std::invalid_argument("<source>: ...")
// naming the byte offset of the first inconsistency:
// - header lines: FIELDS, SIZE, TYPE (COUNT optional) of equal length, sizes 1/2/4/8,
//   types F/I/U (F of size 4 or 8), WIDTH, HEIGHT and POINTS = WIDTH * HEIGHT all present,
//   fields x, y and z present once each, no blank lines, and a DATA line within the first 64 KiB;
// - data: binary holds POINTS * point size bytes; binary_compressed declares an
//   uncompressed size equal to that and a compressed size within the file; ascii has POINTS
//   lines of numbers, one value per element.
// max_points bounds POINTS (a budget against absurd headers).
PcdHeader check_pcd(const std::string& bytes, const std::string& source, size_t max_points = size_t{1} << 27);

}  // namespace posemotion::io
