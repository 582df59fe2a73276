#include "io/file_bytes.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace posemotion::io {

std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::invalid_argument(path + ": cannot open file (" + std::strerror(errno) + ")");
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw std::invalid_argument(path + ": read error");
  return buffer.str();
}

std::string quoted(const char* first, const char* last) {
  static const char* kHex = "0123456789abcdef";
  std::string out = "'";
  const char* end = last - first > 32 ? first + 32 : last;
  for (const char* p = first; p < end; ++p) {
    const auto c = static_cast<unsigned char>(*p);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (end < last) out += "...";
  return out + "'";
}

}  // namespace posemotion::io
