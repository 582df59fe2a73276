// PLY point-set reader: the vertex element only (own parser, so the Stanford scans with
// CRLF line ends and their range_grid elements read reliably).
#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "io/point_cloud.hpp"

namespace posemotion::io {
namespace {

enum class Format { kAscii, kBinaryLE, kBinaryBE };

struct Property {
  std::string name;
  std::string type;        // scalar type, or the item type of a list
  std::string count_type;  // non-empty for list properties
};

struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> properties;
};

int type_size(const std::string& t, const std::string& path) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  throw std::invalid_argument(path + ": unknown PLY property type '" + t + "'");
}

double read_binary(std::istream& in, const std::string& t, bool big_endian, const std::string& path) {
  const int size = type_size(t, path);
  unsigned char buf[8];
  if (!in.read(reinterpret_cast<char*>(buf), size))
    throw std::invalid_argument(path + ": truncated binary PLY data");
  const bool host_little = [] { const uint16_t x = 1; return *reinterpret_cast<const uint8_t*>(&x) == 1; }();
  if (big_endian == host_little) std::reverse(buf, buf + size);
  auto as = [&](auto v) { std::memcpy(&v, buf, sizeof(v)); return static_cast<double>(v); };
  if (t == "char" || t == "int8") return as(int8_t{});
  if (t == "uchar" || t == "uint8") return as(uint8_t{});
  if (t == "short" || t == "int16") return as(int16_t{});
  if (t == "ushort" || t == "uint16") return as(uint16_t{});
  if (t == "int" || t == "int32") return as(int32_t{});
  if (t == "uint" || t == "uint32") return as(uint32_t{});
  if (t == "float" || t == "float32") return as(float{});
  return as(double{});
}

std::string strip_cr(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == '\n')) s.pop_back();
  return s;
}

}  // namespace

PointCloudData read_ply_points(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open file");
  std::string line;
  if (!std::getline(in, line) || strip_cr(line) != "ply")
    throw std::invalid_argument(path + ": not a PLY file (missing 'ply' magic)");
  Format format = Format::kAscii;
  bool have_format = false;
  std::vector<Element> elements;
  bool ended = false;
  while (std::getline(in, line)) {
    line = strip_cr(line);
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string f;
      ls >> f;
      if (f == "ascii") format = Format::kAscii;
      else if (f == "binary_little_endian") format = Format::kBinaryLE;
      else if (f == "binary_big_endian") format = Format::kBinaryBE;
      else throw std::invalid_argument(path + ": unknown PLY format '" + f + "'");
      have_format = true;
    } else if (word == "element") {
      Element e;
      if (!(ls >> e.name >> e.count) || e.count < 0)
        throw std::invalid_argument(path + ": malformed PLY element line '" + line + "'");
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw std::invalid_argument(path + ": PLY property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        ls >> p.count_type >> p.type >> p.name;
        type_size(p.count_type, path);
      } else {
        p.type = t;
        ls >> p.name;
      }
      type_size(p.type, path);
      if (p.name.empty()) throw std::invalid_argument(path + ": PLY property without a name");
      elements.back().properties.push_back(p);
    } else if (word == "end_header") {
      ended = true;
      break;
    }
  }
  if (!have_format || !ended) throw std::invalid_argument(path + ": incomplete PLY header");

  PointCloudData out;
  bool found_vertex = false;
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex";
    int ix[3] = {-1, -1, -1}, in_[3] = {-1, -1, -1}, ic[3] = {-1, -1, -1};
    const char* xyz[3] = {"x", "y", "z"};
    const char* nxyz[3] = {"nx", "ny", "nz"};
    const char* rgb[3] = {"red", "green", "blue"};
    for (int k = 0; k < static_cast<int>(e.properties.size()); ++k) {
      for (int a = 0; a < 3; ++a) {
        if (e.properties[k].name == xyz[a]) ix[a] = k;
        if (e.properties[k].name == nxyz[a]) in_[a] = k;
        if (e.properties[k].name == rgb[a]) ic[a] = k;
      }
    }
    const bool has_normals = in_[0] >= 0 && in_[1] >= 0 && in_[2] >= 0;
    const bool has_colors = ic[0] >= 0 && ic[1] >= 0 && ic[2] >= 0;
    if (is_vertex) {
      if (ix[0] < 0 || ix[1] < 0 || ix[2] < 0)
        throw std::invalid_argument(path + ": PLY vertex element lacks x, y or z");
      out.points.resize(e.count, 3);
      if (has_normals) out.normals.resize(e.count, 3);
      if (has_colors) out.colors.resize(e.count, 3);
    }
    std::vector<double> values(e.properties.size());
    for (long long r = 0; r < e.count; ++r) {
      if (format == Format::kAscii) {
        if (!std::getline(in, line))
          throw std::invalid_argument(path + ": PLY data ends early in element '" + e.name + "'");
        if (!is_vertex) continue;  // one line per item, whatever its lists hold
        std::istringstream ls(line);
        for (size_t k = 0; k < e.properties.size(); ++k) {
          if (!e.properties[k].count_type.empty()) {
            double cnt;
            if (!(ls >> cnt)) throw std::invalid_argument(path + ": malformed PLY vertex line");
            for (long long m = 0; m < static_cast<long long>(cnt); ++m) { double d; ls >> d; }
            values[k] = 0.0;
          } else if (!(ls >> values[k])) {
            throw std::invalid_argument(path + ": malformed PLY vertex line " + std::to_string(r) +
                                        ": '" + strip_cr(line) + "'");
          }
        }
      } else {
        const bool be = format == Format::kBinaryBE;
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const Property& p = e.properties[k];
          if (!p.count_type.empty()) {
            const double cnt = read_binary(in, p.count_type, be, path);
            if (cnt < 0) throw std::invalid_argument(path + ": negative PLY list size");
            for (long long m = 0; m < static_cast<long long>(cnt); ++m) read_binary(in, p.type, be, path);
            values[k] = 0.0;
          } else {
            values[k] = read_binary(in, p.type, be, path);
          }
        }
        if (!is_vertex) continue;
      }
      for (int a = 0; a < 3; ++a) {
        out.points(r, a) = values[ix[a]];
        if (has_normals) out.normals(r, a) = values[in_[a]];
        if (has_colors) out.colors(r, a) = static_cast<uint8_t>(std::clamp(values[ic[a]], 0.0, 255.0));
      }
    }
    if (is_vertex) {
      found_vertex = true;
      break;  // later elements (faces, range grids) are not needed
    }
  }
  if (!found_vertex) throw std::invalid_argument(path + ": PLY file has no vertex element");
  out.width = static_cast<int>(out.points.rows());
  out.height = 1;
  return out;
}

PointCloudData read_point_cloud(const std::string& path) {
  std::string ext;
  const auto dot = path.find_last_of('.');
  if (dot != std::string::npos) ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "ply") return read_ply_points(path);
  if (ext == "pcd") return read_pcd_points(path);
  throw std::invalid_argument(path + ": unsupported point-cloud extension (expected .pcd or .ply)");
}

}  // namespace posemotion::io
