#pragma once
// Whole-file reading shared by the readers, with errors that name the file.
#include <string>

namespace posemotion::io {

// Returns the file's bytes; throws std::invalid_argument("<path>: cannot open ...").
std::string read_file_bytes(const std::string& path);

}  // namespace posemotion::io
