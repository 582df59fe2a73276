#pragma once
// Whole-file reading shared by the readers, with errors that name the file.
#include <string>

namespace posemotion::io {

// Returns the file's bytes; throws std::invalid_argument("<path>: cannot open ...").
std::string read_file_bytes(const std::string& path);

// File content for an error message: at most 32 bytes, quoted, with anything but
// printable ASCII written as \xNN (messages must stay valid UTF-8 for Python).
std::string quoted(const char* first, const char* last);
inline std::string quoted(const std::string& s) { return quoted(s.data(), s.data() + s.size()); }

}  // namespace posemotion::io
