#pragma once
// Whole-file reading and atomic writing shared by every reader and writer, with errors that
// name the file. Every path is checked the same way: no NUL bytes (a C API would silently cut
// the name there), and a reader refuses anything that is not a regular file at once (a
// directory or a FIFO would otherwise fail deep inside a parser, or block forever).
#include <cstddef>
#include <cstdint>
#include <string>

namespace posemotion::io {

// Throws std::invalid_argument("path: ...") if `path` is empty or holds a NUL byte.
void require_valid_path(const std::string& path);

// Throws std::invalid_argument("<path>: ...") unless `path` names an existing regular file that
// can be opened for reading.
void require_readable_file(const std::string& path);

// Returns the file's bytes after require_readable_file; throws std::invalid_argument naming the
// file on any failure.
std::string read_file_bytes(const std::string& path);

// Writes `bytes` to a temporary file in the directory of `path`, flushes it to the disk and
// renames it over `path`, so a reader sees either the old file or the whole new one, never a
// partial write (a crash or a full disk mid-write leaves the old file in place). Throws
// std::invalid_argument naming the file on failure, after removing the temporary file.
void write_file_atomically(const std::string& path, const char* bytes, size_t size);
inline void write_file_atomically(const std::string& path, const std::string& bytes) {
  write_file_atomically(path, bytes.data(), bytes.size());
}

// CRC-32 (ISO-HDLC, as zlib and PNG use: reflected polynomial 0xEDB88320), continuing from
// `crc` (0 to start).
std::uint32_t crc32(const void* data, size_t n, std::uint32_t crc = 0);

// File content for an error message: at most 32 bytes, quoted, with anything but
// printable ASCII written as \xNN (messages must stay valid UTF-8 for Python).
std::string quoted(const char* first, const char* last);
inline std::string quoted(const std::string& s) { return quoted(s.data(), s.data() + s.size()); }

}  // namespace posemotion::io
