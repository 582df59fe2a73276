#include "io/file_bytes.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace posemotion::io {

void require_valid_path(const std::string& path) {
  if (path.empty()) throw std::invalid_argument("path: empty file name");
  if (path.find('\0') != std::string::npos)
    throw std::invalid_argument("path: file name holds a NUL byte at position " + std::to_string(path.find('\0')));
}

void require_readable_file(const std::string& path) {
  namespace fs = std::filesystem;
  require_valid_path(path);
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw std::invalid_argument(path + ": no such file");
  if (fs::is_directory(status)) throw std::invalid_argument(path + ": is a directory, not a file");
  if (!fs::is_regular_file(status)) throw std::invalid_argument(path + ": not a regular file");
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw std::invalid_argument(path + ": cannot open for reading (" + std::strerror(errno) + ")");
}

std::string read_file_bytes(const std::string& path) {
  require_readable_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open file (" + std::strerror(errno) + ")");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw std::invalid_argument(path + ": read error");
  return buffer.str();
}

void write_file_atomically(const std::string& path, const char* bytes, size_t size) {
  namespace fs = std::filesystem;
  require_valid_path(path);
  std::error_code ec;
  if (fs::is_directory(fs::status(path, ec))) throw std::invalid_argument(path + ": is a directory, not a file");
  // Unique within the process (counter) and across processes (pid); same directory, so that
  // rename() stays on one file system and is atomic.
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw std::invalid_argument(path + ": cannot open for writing (" + std::strerror(errno) + ")");
  auto fail = [&](const char* what) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    throw std::invalid_argument(path + ": " + what + " (" + reason + ")");
  };
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, bytes + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed");
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) fail("flush to disk failed");
  if (::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::invalid_argument(path + ": write failed (" + reason + ")");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::invalid_argument(path + ": cannot replace the file (" + reason + ")");
  }
}

std::uint32_t crc32(const void* data, size_t n, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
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
