// PCD point-set reader (ascii, binary and binary_compressed), on the layout check_pcd has
// validated. PCL's own PCD reader is not used: fuzzing found three inputs that crash PCL 1.13's
// PCDReader (a whitespace-only header line, and two whose data sections it sizes differently
// from their headers) within minutes, and every one of them is a file our check accepts or
// could only refuse with rules PCL does not document. Reading the fields ourselves leaves no
// such gap: every byte read is inside the buffer the header was checked against.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/file_bytes.hpp"
#include "io/pcd_header.hpp"
#include "io/point_cloud.hpp"

namespace posemotion::io {
namespace {

[[noreturn]] void corrupt(const std::string& path, const std::string& what) {
  throw std::invalid_argument(path + ": corrupt PCD file (" + what + ")");
}

// LZF decompression (the format of PCL's binary_compressed; Marc Lehmann's liblzf): a control
// byte below 32 starts a run of ctrl + 1 literals, otherwise a back reference of length
// (ctrl >> 5) + 2 (7 means one more length byte follows) at distance ((ctrl & 31) << 8) + next + 1.
std::vector<unsigned char> lzf_decompress(const unsigned char* in, size_t n, size_t out_size, const std::string& path) {
  std::vector<unsigned char> out(out_size);
  size_t ip = 0, op = 0;
  while (ip < n) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const size_t len = ctrl + 1;
      if (ip + len > n || op + len > out_size) corrupt(path, "compressed literal run past the end");
      std::memcpy(out.data() + op, in + ip, len);
      ip += len;
      op += len;
      continue;
    }
    size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= n) corrupt(path, "compressed data ends inside a length");
      len += in[ip++];
    }
    if (ip >= n) corrupt(path, "compressed data ends inside a reference");
    const size_t distance = ((ctrl & 31u) << 8) + in[ip++] + 1;
    len += 2;
    if (distance > op || op + len > out_size) corrupt(path, "compressed back reference out of range");
    for (size_t k = 0; k < len; ++k, ++op) out[op] = out[op - distance];  // may overlap: byte by byte
  }
  if (op != out_size)
    corrupt(path, "compressed data decodes to " + std::to_string(op) + " bytes, not " + std::to_string(out_size));
  return out;
}

// Where element `e` of field `f` of point `i` lies in the decoded data: interleaved points
// (ascii is parsed into this layout, binary is stored so) or one block per field (compressed).
struct Layout {
  const PcdHeader* h;
  std::vector<size_t> field_offset;  // bytes into a point (interleaved) or into the data (blocks)
  bool blocks = false;
  size_t at(size_t f, size_t i, size_t e) const {
    const PcdField& fd = h->fields[f];
    const size_t element = static_cast<size_t>(fd.size);
    if (blocks) return field_offset[f] + (i * static_cast<size_t>(fd.count) + e) * element;
    return i * h->point_bytes + field_offset[f] + e * element;
  }
};

double number_at(const unsigned char* p, const PcdField& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      } else {
        double v;
        std::memcpy(&v, p, 8);
        return v;
      }
    case 'U': {
      std::uint64_t v = 0;
      std::memcpy(&v, p, static_cast<size_t>(f.size));  // little-endian, as PCL writes
      return static_cast<double>(v);
    }
    default: {
      std::int64_t v = 0;
      std::memcpy(&v, p, static_cast<size_t>(f.size));
      const int shift = 64 - 8 * f.size;
      return static_cast<double>((v << shift) >> shift);  // sign-extend
    }
  }
}

// ascii rows into the interleaved binary layout, each value written as its field's type.
std::vector<unsigned char> parse_ascii(const std::string& bytes, const PcdHeader& h, const std::string& path) {
  std::vector<unsigned char> out(h.points * h.point_bytes);
  const char* p = bytes.data() + h.data_offset;
  const char* end = bytes.data() + bytes.size();
  std::string token;
  size_t offset = 0;
  for (size_t i = 0; i < h.points; ++i) {
    for (const PcdField& f : h.fields) {
      for (int e = 0; e < f.count; ++e) {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
        const char* start = p;
        while (p < end && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') ++p;
        token.assign(start, p);
        char* stop = nullptr;
        const double v = std::strtod(token.c_str(), &stop);
        if (token.empty() || stop != token.c_str() + token.size()) corrupt(path, "point " + std::to_string(i));
        unsigned char* dst = out.data() + offset;
        if (f.type == 'F' && f.size == 4) {
          const float x = static_cast<float>(v);
          std::memcpy(dst, &x, 4);
        } else if (f.type == 'F') {
          std::memcpy(dst, &v, 8);
        } else if (f.type == 'U') {
          // PCL writes an unsigned rgb as an integer; values outside the type wrap as in C
          const std::uint64_t x = v < 0 || !(v < 1.8446744073709552e19) ? 0 : static_cast<std::uint64_t>(v);
          std::memcpy(dst, &x, static_cast<size_t>(f.size));
        } else {
          const std::int64_t x = !(std::abs(v) < 9.2e18) ? 0 : static_cast<std::int64_t>(v);
          std::memcpy(dst, &x, static_cast<size_t>(f.size));
        }
        offset += static_cast<size_t>(f.size);
      }
    }
  }
  return out;
}

int field_index(const PcdHeader& h, const char* name) {
  for (size_t i = 0; i < h.fields.size(); ++i)
    if (h.fields[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

PointCloudData read_pcd_points(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  const PcdHeader h = check_pcd(bytes, path);
  std::vector<unsigned char> decoded;
  const unsigned char* data = nullptr;
  Layout layout{&h, std::vector<size_t>(h.fields.size(), 0), false};
  if (h.data == "binary") {
    data = reinterpret_cast<const unsigned char*>(bytes.data()) + h.data_offset;
  } else if (h.data == "binary_compressed") {
    std::uint32_t compressed = 0;
    std::memcpy(&compressed, bytes.data() + h.data_offset, 4);
    decoded = lzf_decompress(reinterpret_cast<const unsigned char*>(bytes.data()) + h.data_offset + 8, compressed,
                             h.points * h.point_bytes, path);
    data = decoded.data();
    layout.blocks = true;
  } else {
    decoded = parse_ascii(bytes, h, path);
    data = decoded.data();
  }
  size_t offset = 0;
  for (size_t f = 0; f < h.fields.size(); ++f) {
    layout.field_offset[f] = offset;
    const size_t field_bytes = static_cast<size_t>(h.fields[f].size) * static_cast<size_t>(h.fields[f].count);
    offset += layout.blocks ? field_bytes * h.points : field_bytes;
  }

  const auto read3 = [&](const char* a, const char* b, const char* c, auto& out) {
    const int idx[3] = {field_index(h, a), field_index(h, b), field_index(h, c)};
    out.resize(static_cast<Eigen::Index>(h.points), 3);
    for (size_t i = 0; i < h.points; ++i)
      for (int k = 0; k < 3; ++k)
        out(static_cast<Eigen::Index>(i), k) = number_at(data + layout.at(idx[k], i, 0), h.fields[idx[k]]);
  };
  PointCloudData cloud;
  read3("x", "y", "z", cloud.points);
  if (field_index(h, "normal_x") >= 0 && field_index(h, "normal_y") >= 0 && field_index(h, "normal_z") >= 0)
    read3("normal_x", "normal_y", "normal_z", cloud.normals);
  int rgb = field_index(h, "rgb");
  if (rgb < 0) rgb = field_index(h, "rgba");
  if (rgb >= 0 && h.fields[rgb].size == 4) {
    // packed 0x00RRGGBB (PCL stores it in a float's bits or a uint32), little-endian bytes b, g, r
    cloud.colors.resize(static_cast<Eigen::Index>(h.points), 3);
    for (size_t i = 0; i < h.points; ++i) {
      const unsigned char* p = data + layout.at(static_cast<size_t>(rgb), i, 0);
      cloud.colors.row(static_cast<Eigen::Index>(i)) << p[2], p[1], p[0];
    }
  }
  cloud.width = static_cast<int>(h.width);
  cloud.height = static_cast<int>(h.height);
  cloud.organized = h.height > 1;
  return cloud;
}

}  // namespace posemotion::io
