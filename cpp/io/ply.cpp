// Over 400 lines on purpose: reading (ASCII and both binary byte orders) and writing PLY share
// one header model (elements, properties, types); splitting them would expose it in a header.
#include "io/ply.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "io/file_bytes.hpp"

namespace posemotion::io {
namespace {

enum class Type { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

size_t type_size(Type t) {
  switch (t) {
    case Type::kInt8:
    case Type::kUint8: return 1;
    case Type::kInt16:
    case Type::kUint16: return 2;
    case Type::kInt32:
    case Type::kUint32:
    case Type::kFloat32: return 4;
    case Type::kFloat64: return 8;
  }
  return 0;
}
bool is_float(Type t) { return t == Type::kFloat32 || t == Type::kFloat64; }

bool parse_type(const std::string& s, Type& t) {
  static const std::pair<const char*, Type> kNames[] = {
      {"char", Type::kInt8},     {"int8", Type::kInt8},       {"uchar", Type::kUint8},    {"uint8", Type::kUint8},
      {"short", Type::kInt16},   {"int16", Type::kInt16},     {"ushort", Type::kUint16},  {"uint16", Type::kUint16},
      {"int", Type::kInt32},     {"int32", Type::kInt32},     {"uint", Type::kUint32},    {"uint32", Type::kUint32},
      {"float", Type::kFloat32}, {"float32", Type::kFloat32}, {"double", Type::kFloat64}, {"float64", Type::kFloat64}};
  for (const auto& [name, type] : kNames) {
    if (s == name) {
      t = type;
      return true;
    }
  }
  return false;
}

struct Property {
  std::string name;
  Type type = Type::kFloat32;
  bool is_list = false;
  Type count_type = Type::kUint8;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

enum class Encoding { kAscii, kLittle, kBig };

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw std::invalid_argument(name + ": " + what);
}

bool host_is_little_endian() {
  const uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// Sequential reader of the body, ascii tokens or binary values, bounds-checked.
class BodyReader {
 public:
  BodyReader(const std::string& bytes, size_t pos, Encoding enc, const std::string& name)
      : data_(bytes.data()),
        pos_(pos),
        end_(bytes.size()),
        enc_(enc),
        name_(name),
        swap_(enc != Encoding::kAscii && ((enc == Encoding::kLittle) != host_is_little_endian())) {}

  size_t remaining() const { return end_ - pos_; }
  void set_context(const char* element, uint64_t index) {
    element_ = element;
    index_ = index;
  }

  double number(Type t) {
    if (enc_ == Encoding::kAscii) return ascii_number(t);
    return binary_value(t);
  }
  int64_t integer(Type t) {
    if (is_float(t))
      fail(name_,
           "list count/index of element " + quoted(element_, element_ + std::strlen(element_)) + " has a float type");
    if (enc_ == Encoding::kAscii) {
      const double v = ascii_number(t);
      return static_cast<int64_t>(v);
    }
    return static_cast<int64_t>(binary_value(t));
  }

 private:
  [[noreturn]] void truncated() const {
    std::ostringstream msg;
    msg << "file is truncated or corrupt: unexpected end of data in element "
        << quoted(element_, element_ + std::strlen(element_)) << " number " << index_;
    fail(name_, msg.str());
  }

  double ascii_number(Type t) {
    while (pos_ < end_ && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    if (pos_ >= end_) truncated();
    const char* first = data_ + pos_;
    const char* last = first;
    while (last < data_ + end_ && !std::isspace(static_cast<unsigned char>(*last))) ++last;
    double value = 0.0;
    std::from_chars_result r{};
    if (is_float(t)) {
      r = std::from_chars(first, last, value);
    } else {
      int64_t iv = 0;
      r = std::from_chars(first, last, iv);
      value = static_cast<double>(iv);
    }
    if (r.ec != std::errc() || r.ptr != last) {
      std::ostringstream msg;
      msg << "bad number " << quoted(first, last) << " in element "
          << quoted(element_, element_ + std::strlen(element_)) << " number " << index_;
      fail(name_, msg.str());
    }
    pos_ = static_cast<size_t>(last - data_);
    if (!is_float(t)) check_int_range(t, value);
    return value;
  }

  void check_int_range(Type t, double v) const {
    double lo = 0, hi = 0;
    switch (t) {
      case Type::kInt8:
        lo = -128;
        hi = 127;
        break;
      case Type::kUint8:
        lo = 0;
        hi = 255;
        break;
      case Type::kInt16:
        lo = -32768;
        hi = 32767;
        break;
      case Type::kUint16:
        lo = 0;
        hi = 65535;
        break;
      case Type::kInt32:
        lo = -2147483648.0;
        hi = 2147483647.0;
        break;
      case Type::kUint32:
        lo = 0;
        hi = 4294967295.0;
        break;
      default: return;
    }
    if (v < lo || v > hi) {
      std::ostringstream msg;
      msg << "value " << v << " out of range of its integer type in element "
          << quoted(element_, element_ + std::strlen(element_)) << " number " << index_;
      fail(name_, msg.str());
    }
  }

  template <typename T>
  T load() {
    if (remaining() < sizeof(T)) truncated();
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    if (swap_) std::reverse(raw, raw + sizeof(T));
    T v;
    std::memcpy(&v, raw, sizeof(T));
    return v;
  }

  double binary_value(Type t) {
    switch (t) {
      case Type::kInt8: return load<int8_t>();
      case Type::kUint8: return load<uint8_t>();
      case Type::kInt16: return load<int16_t>();
      case Type::kUint16: return load<uint16_t>();
      case Type::kInt32: return load<int32_t>();
      case Type::kUint32: return load<uint32_t>();
      case Type::kFloat32: return load<float>();
      case Type::kFloat64: return load<double>();
    }
    return 0.0;
  }

  const char* data_;
  size_t pos_, end_;
  Encoding enc_;
  const std::string& name_;
  bool swap_;
  const char* element_ = "header";
  uint64_t index_ = 0;
};

std::vector<std::string> split_words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

// Smallest number of body bytes one instance of the element can occupy.
size_t min_record_bytes(const Element& e, Encoding enc) {
  size_t bytes = 0;
  for (const auto& p : e.properties) {
    if (enc == Encoding::kAscii) bytes += 2;  // a digit and a separator
    else bytes += p.is_list ? type_size(p.count_type) : type_size(p.type);
  }
  return std::max<size_t>(bytes, 1);
}

int find_property(const Element& e, const char* name) {
  for (size_t i = 0; i < e.properties.size(); ++i) {
    if (e.properties[i].name == name && !e.properties[i].is_list) return static_cast<int>(i);
  }
  return -1;
}

uint8_t to_color(double v, Type t) {
  if (is_float(t)) v *= 255.0;
  if (!std::isfinite(v)) return 0;
  return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

}  // namespace

Mesh parse_ply(const std::string& bytes, const std::string& name, double scale) {
  if (!(std::isfinite(scale) && scale > 0.0)) fail("scale", "must be a finite positive number");
  // ---- header ----
  size_t pos = 0;
  std::vector<Element> elements;
  Encoding enc = Encoding::kAscii;
  bool have_format = false, have_end = false;
  size_t line_no = 0;
  while (pos < bytes.size()) {
    const size_t nl = bytes.find('\n', pos);
    if (nl == std::string::npos) break;
    std::string line = bytes.substr(pos, nl - pos);
    pos = nl + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++line_no;
    if (line_no == 1) {
      if (line != "ply") fail(name, "not a PLY file (first line is not 'ply')");
      continue;
    }
    const auto w = split_words(line);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    const std::string where = " (header line " + std::to_string(line_no) + ")";
    if (w[0] == "format") {
      if (w.size() < 2) fail(name, "format line without a format" + where);
      if (w[1] == "ascii") enc = Encoding::kAscii;
      else if (w[1] == "binary_little_endian") enc = Encoding::kLittle;
      else if (w[1] == "binary_big_endian") enc = Encoding::kBig;
      else fail(name, "unknown PLY format " + quoted(w[1]) + where);
      have_format = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) fail(name, "malformed element line" + where);
      Element e;
      e.name = w[1];
      const auto r = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      if (r.ec != std::errc() || r.ptr != w[2].data() + w[2].size()) {
        fail(name, "bad element count " + quoted(w[2]) + where);
      }
      elements.push_back(e);
    } else if (w[0] == "property") {
      if (elements.empty()) fail(name, "property before any element" + where);
      Property p;
      if (w.size() == 5 && w[1] == "list") {
        p.is_list = true;
        if (!parse_type(w[2], p.count_type) || !parse_type(w[3], p.type)) {
          fail(name, "unknown list property type" + where);
        }
        if (is_float(p.count_type)) fail(name, "list count type must be an integer type" + where);
        p.name = w[4];
      } else if (w.size() == 3) {
        if (!parse_type(w[1], p.type)) fail(name, "unknown property type " + quoted(w[1]) + where);
        p.name = w[2];
      } else {
        fail(name, "malformed property line" + where);
      }
      elements.back().properties.push_back(p);
    } else if (w[0] == "end_header") {
      have_end = true;
      break;
    } else {
      fail(name, "unknown header keyword " + quoted(w[0]) + where);
    }
  }
  if (line_no == 0) fail(name, "empty file or not a PLY file");
  if (!have_end) fail(name, "PLY header has no end_header line (truncated?)");
  if (!have_format) fail(name, "PLY header has no format line");

  // ---- body ----
  BodyReader in(bytes, pos, enc, name);
  std::vector<double> verts, normals;
  std::vector<uint8_t> colors;
  std::vector<int32_t> faces;
  bool have_vertex = false, want_normals = false, want_colors = false;
  uint64_t vertex_count = 0;
  std::vector<double> values;
  for (const Element& e : elements) {
    const size_t min_bytes = min_record_bytes(e, enc);
    if (e.count > in.remaining() / min_bytes + 1) {
      std::ostringstream msg;
      msg << "file is truncated or corrupt: element " << quoted(e.name) << " declares " << e.count
          << " entries but only " << in.remaining() << " bytes follow";
      fail(name, msg.str());
    }
    const size_t count = static_cast<size_t>(e.count);
    if (e.name == "vertex") {
      if (have_vertex) fail(name, "more than one vertex element");
      have_vertex = true;
      vertex_count = e.count;
      const int ix = find_property(e, "x"), iy = find_property(e, "y"), iz = find_property(e, "z");
      if (ix < 0 || iy < 0 || iz < 0) fail(name, "vertex element lacks x, y or z");
      const int inx = find_property(e, "nx"), iny = find_property(e, "ny"), inz = find_property(e, "nz");
      const int ir = find_property(e, "red"), ig = find_property(e, "green"), ib = find_property(e, "blue");
      want_normals = inx >= 0 && iny >= 0 && inz >= 0;
      want_colors = ir >= 0 && ig >= 0 && ib >= 0;
      verts.reserve(3 * count);
      if (want_normals) normals.reserve(3 * count);
      if (want_colors) colors.reserve(3 * count);
      values.assign(e.properties.size(), 0.0);
      for (size_t i = 0; i < count; ++i) {
        in.set_context("vertex", i);
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const Property& p = e.properties[k];
          if (p.is_list) {
            const int64_t n = in.integer(p.count_type);
            if (n < 0) fail(name, "negative list length in element 'vertex'");
            for (int64_t j = 0; j < n; ++j) in.number(p.type);
          } else {
            values[k] = in.number(p.type);
          }
        }
        verts.push_back(values[ix] * scale);
        verts.push_back(values[iy] * scale);
        verts.push_back(values[iz] * scale);
        if (want_normals) {
          normals.push_back(values[inx]);
          normals.push_back(values[iny]);
          normals.push_back(values[inz]);
        }
        if (want_colors) {
          colors.push_back(to_color(values[ir], e.properties[ir].type));
          colors.push_back(to_color(values[ig], e.properties[ig].type));
          colors.push_back(to_color(values[ib], e.properties[ib].type));
        }
      }
    } else if (e.name == "face") {
      int list_index = -1;
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) list_index = static_cast<int>(k);
      }
      if (list_index < 0) fail(name, "face element has no 'vertex_indices' list");
      faces.reserve(3 * std::min<size_t>(count, in.remaining()));
      std::vector<int32_t> polygon;
      for (size_t i = 0; i < count; ++i) {
        in.set_context("face", i);
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const Property& p = e.properties[k];
          if (!p.is_list) {
            in.number(p.type);
            continue;
          }
          const int64_t n = in.integer(p.count_type);
          if (n < 0) fail(name, "negative list length in element 'face'");
          if (static_cast<int>(k) != list_index) {
            for (int64_t j = 0; j < n; ++j) in.number(p.type);
            continue;
          }
          if (n < 3) {
            std::ostringstream msg;
            msg << "face " << i << " has " << n << " vertices (at least 3 needed)";
            fail(name, msg.str());
          }
          polygon.clear();
          for (int64_t j = 0; j < n; ++j) {
            const int64_t index = in.integer(p.type);
            if (index < 0 || static_cast<uint64_t>(index) >= vertex_count || !have_vertex) {
              std::ostringstream msg;
              msg << "face " << i << " refers to vertex " << index << " but the file has " << vertex_count
                  << " vertices" << (have_vertex ? "" : " before the face element");
              fail(name, msg.str());
            }
            polygon.push_back(static_cast<int32_t>(index));
          }
          for (size_t j = 1; j + 1 < polygon.size(); ++j) {  // fan triangulation
            faces.push_back(polygon[0]);
            faces.push_back(polygon[j]);
            faces.push_back(polygon[j + 1]);
          }
        }
      }
    } else {
      for (size_t i = 0; i < count; ++i) {  // unknown element: read and ignore
        in.set_context(e.name.c_str(), i);
        for (const Property& p : e.properties) {
          if (!p.is_list) {
            in.number(p.type);
            continue;
          }
          const int64_t n = in.integer(p.count_type);
          if (n < 0) fail(name, "negative list length in element " + quoted(e.name));
          for (int64_t j = 0; j < n; ++j) in.number(p.type);
        }
      }
    }
  }
  if (!have_vertex) fail(name, "PLY file has no vertex element");

  Mesh mesh;
  const Eigen::Index nv = static_cast<Eigen::Index>(verts.size() / 3);
  mesh.vertices = Eigen::Map<const Vertices>(verts.data(), nv, 3);
  mesh.faces = Eigen::Map<const Faces>(faces.data(), static_cast<Eigen::Index>(faces.size() / 3), 3);
  if (want_normals) mesh.normals = Eigen::Map<const Normals>(normals.data(), nv, 3);
  if (want_colors) mesh.colors = Eigen::Map<const Colors>(colors.data(), nv, 3);
  try {
    validate_mesh(mesh);
  } catch (const std::invalid_argument& error) {
    fail(name, error.what());
  }
  return mesh;
}

Mesh read_ply(const std::string& path, double scale) { return parse_ply(read_file_bytes(path), path, scale); }

namespace {
template <typename T>
void put(std::string& out, T value, bool swap) {
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (swap) std::reverse(raw, raw + sizeof(T));
  out.append(reinterpret_cast<const char*>(raw), sizeof(T));
}
}  // namespace

std::string format_ply(const Mesh& mesh, PlyFormat format, double scale) {
  if (!(std::isfinite(scale) && scale > 0.0)) fail("scale", "must be a finite positive number");
  std::ostringstream header;
  header << "ply\nformat "
         << (format == PlyFormat::kAscii                ? "ascii"
             : format == PlyFormat::kBinaryLittleEndian ? "binary_little_endian"
                                                        : "binary_big_endian")
         << " 1.0\ncomment written by posemotion\nelement vertex " << mesh.vertices.rows()
         << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (mesh.has_normals()) header << "property float nx\nproperty float ny\nproperty float nz\n";
  if (mesh.has_colors()) header << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header << "element face " << mesh.faces.rows() << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string out = header.str();
  const bool swap =
      format != PlyFormat::kAscii && ((format == PlyFormat::kBinaryLittleEndian) != host_is_little_endian());
  std::ostringstream text;
  text.precision(9);
  for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i) {
    float v[6];
    for (int k = 0; k < 3; ++k) v[k] = static_cast<float>(mesh.vertices(i, k) / scale);
    if (mesh.has_normals())
      for (int k = 0; k < 3; ++k) v[3 + k] = static_cast<float>(mesh.normals(i, k));
    const int nf = mesh.has_normals() ? 6 : 3;
    if (format == PlyFormat::kAscii) {
      for (int k = 0; k < nf; ++k) text << v[k] << ' ';
      if (mesh.has_colors())
        for (int k = 0; k < 3; ++k) text << int(mesh.colors(i, k)) << ' ';
      text << '\n';
    } else {
      for (int k = 0; k < nf; ++k) put(out, v[k], swap);
      if (mesh.has_colors())
        for (int k = 0; k < 3; ++k) put(out, mesh.colors(i, k), swap);
    }
  }
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    if (format == PlyFormat::kAscii) {
      text << "3 " << mesh.faces(f, 0) << ' ' << mesh.faces(f, 1) << ' ' << mesh.faces(f, 2) << '\n';
    } else {
      put(out, uint8_t{3}, swap);
      for (int k = 0; k < 3; ++k) put(out, mesh.faces(f, k), swap);
    }
  }
  if (format == PlyFormat::kAscii) out += text.str();
  return out;
}

void write_ply(const Mesh& mesh, const std::string& path, PlyFormat format, double scale) {
  const std::string bytes = format_ply(mesh, format, scale);
  write_file_atomically(path, bytes);
}

}  // namespace posemotion::io
