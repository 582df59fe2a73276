#include "io/obj.hpp"

#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "io/file_bytes.hpp"

namespace posemotion::io {
namespace {

[[noreturn]] void fail_line(const std::string& name, size_t line_no, const std::string& what) {
  throw std::invalid_argument(name + ": line " + std::to_string(line_no) + ": " + what);
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Splits a line into whitespace-separated views (no allocation per token).
void tokens_of(const char* first, const char* last, std::vector<std::pair<const char*, const char*>>& out) {
  out.clear();
  const char* p = first;
  while (p < last) {
    while (p < last && is_space(*p)) ++p;
    const char* start = p;
    while (p < last && !is_space(*p)) ++p;
    if (p > start) out.emplace_back(start, p);
  }
}

double to_double(const std::pair<const char*, const char*>& tok, const std::string& name, size_t line_no) {
  double v = 0.0;
  const auto r = std::from_chars(tok.first, tok.second, v);
  if (r.ec != std::errc() || r.ptr != tok.second || !std::isfinite(v)) {
    fail_line(name, line_no, "bad number " + quoted(tok.first, tok.second));
  }
  return v;
}

// Resolves a 1-based or negative (relative to the current count) OBJ index to 0-based.
int64_t resolve(const char* first, const char* last, size_t count, const std::string& what, const std::string& name,
                size_t line_no) {
  int64_t v = 0;
  const auto r = std::from_chars(first, last, v);
  if (r.ec != std::errc() || r.ptr != last) {
    fail_line(name, line_no, "bad " + what + " index " + quoted(first, last));
  }
  const int64_t n = static_cast<int64_t>(count);
  const int64_t index = v > 0 ? v - 1 : n + v;
  if (v == 0 || index < 0 || index >= n) {
    fail_line(name, line_no,
              what + " index " + std::to_string(v) + " out of range (" + std::to_string(n) + " defined so far)");
  }
  return index;
}

}  // namespace

Mesh parse_obj(const std::string& text, const std::string& name, double scale) {
  if (!(std::isfinite(scale) && scale > 0.0)) throw std::invalid_argument("scale: must be a finite positive number");
  std::vector<double> positions, vertex_colors, normals;
  bool have_colors = false;
  // Face corners as (position index, normal index or -1), three per triangle.
  std::vector<std::pair<int64_t, int64_t>> corners;
  std::vector<std::pair<int64_t, int64_t>> polygon;
  std::vector<std::pair<const char*, const char*>> tok;
  size_t line_no = 0;
  const char* p = text.data();
  const char* end = text.data() + text.size();
  while (p < end) {
    const char* nl = p;
    while (nl < end && *nl != '\n') ++nl;
    ++line_no;
    tokens_of(p, nl, tok);
    p = nl + 1;
    if (tok.empty() || *tok[0].first == '#') continue;
    const std::string key(tok[0].first, tok[0].second);
    if (key == "v") {
      if (tok.size() != 4 && tok.size() != 5 && tok.size() != 7) {
        fail_line(name, line_no, "'v' needs 3 coordinates (optionally w or r g b)");
      }
      for (int k = 1; k <= 3; ++k) positions.push_back(to_double(tok[k], name, line_no) * scale);
      if (tok.size() == 7) {
        if (!have_colors && positions.size() > 3) {
          fail_line(name, line_no, "vertex colours given for some vertices only");
        }
        have_colors = true;
        for (int k = 4; k <= 6; ++k) vertex_colors.push_back(to_double(tok[k], name, line_no));
      } else if (have_colors) {
        fail_line(name, line_no, "vertex colours given for some vertices only");
      }
    } else if (key == "vn") {
      if (tok.size() != 4) fail_line(name, line_no, "'vn' needs 3 components");
      for (int k = 1; k <= 3; ++k) normals.push_back(to_double(tok[k], name, line_no));
    } else if (key == "f") {
      if (tok.size() < 4) fail_line(name, line_no, "a face needs at least 3 vertices");
      polygon.clear();
      for (size_t k = 1; k < tok.size(); ++k) {
        const char* a = tok[k].first;
        const char* b = tok[k].second;
        const char* s1 = a;
        while (s1 < b && *s1 != '/') ++s1;
        const int64_t v = resolve(a, s1, positions.size() / 3, "vertex", name, line_no);
        int64_t n = -1;
        if (s1 < b) {
          const char* s2 = s1 + 1;
          while (s2 < b && *s2 != '/') ++s2;
          // s1+1 .. s2 is the texture index (ignored, but must be valid when present).
          if (s2 < b) {
            if (s2 + 1 >= b) fail_line(name, line_no, "empty normal index in " + quoted(a, b));
            n = resolve(s2 + 1, b, normals.size() / 3, "normal", name, line_no);
          }
        }
        polygon.emplace_back(v, n);
      }
      for (size_t j = 1; j + 1 < polygon.size(); ++j) {
        corners.push_back(polygon[0]);
        corners.push_back(polygon[j]);
        corners.push_back(polygon[j + 1]);
      }
    }
    // vt, o, g, s, usemtl, mtllib, l, p and unknown statements are ignored.
  }
  const size_t nv = positions.size() / 3;
  if (nv == 0) throw std::invalid_argument(name + ": OBJ file has no vertices");
  bool all_normals = !corners.empty();
  for (const auto& c : corners) all_normals = all_normals && c.second >= 0;

  Mesh mesh;
  auto color_of = [&](size_t v, int k) {
    const double c = vertex_colors[3 * v + static_cast<size_t>(k)] * 255.0;
    return static_cast<uint8_t>(std::lround(std::fmin(255.0, std::fmax(0.0, c))));
  };
  if (!all_normals) {
    mesh.vertices = Eigen::Map<const Vertices>(positions.data(), static_cast<Eigen::Index>(nv), 3);
    if (have_colors) {
      mesh.colors.resize(static_cast<Eigen::Index>(nv), 3);
      for (size_t v = 0; v < nv; ++v)
        for (int k = 0; k < 3; ++k) mesh.colors(static_cast<Eigen::Index>(v), k) = color_of(v, k);
    }
    mesh.faces.resize(static_cast<Eigen::Index>(corners.size() / 3), 3);
    for (size_t i = 0; i < corners.size(); ++i) {
      mesh.faces(static_cast<Eigen::Index>(i / 3), static_cast<Eigen::Index>(i % 3)) =
          static_cast<int32_t>(corners[i].first);
    }
  } else {
    // Split vertices by (position, normal) so that every output vertex has one normal.
    std::map<std::pair<int64_t, int64_t>, int32_t> index_of;
    std::vector<std::pair<int64_t, int64_t>> unique;
    mesh.faces.resize(static_cast<Eigen::Index>(corners.size() / 3), 3);
    for (size_t i = 0; i < corners.size(); ++i) {
      auto [it, inserted] = index_of.emplace(corners[i], static_cast<int32_t>(unique.size()));
      if (inserted) unique.push_back(corners[i]);
      mesh.faces(static_cast<Eigen::Index>(i / 3), static_cast<Eigen::Index>(i % 3)) = it->second;
    }
    const auto n_out = static_cast<Eigen::Index>(unique.size());
    mesh.vertices.resize(n_out, 3);
    mesh.normals.resize(n_out, 3);
    if (have_colors) mesh.colors.resize(n_out, 3);
    for (Eigen::Index i = 0; i < n_out; ++i) {
      const auto [v, n] = unique[static_cast<size_t>(i)];
      for (int k = 0; k < 3; ++k) {
        mesh.vertices(i, k) = positions[3 * static_cast<size_t>(v) + static_cast<size_t>(k)];
        mesh.normals(i, k) = normals[3 * static_cast<size_t>(n) + static_cast<size_t>(k)];
        if (have_colors) mesh.colors(i, k) = color_of(static_cast<size_t>(v), k);
      }
    }
  }
  try {
    validate_mesh(mesh);
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(name + ": " + error.what());
  }
  return mesh;
}

Mesh read_obj(const std::string& path, double scale) { return parse_obj(read_file_bytes(path), path, scale); }

}  // namespace posemotion::io
