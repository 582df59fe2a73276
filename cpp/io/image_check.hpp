#pragma once
// Structural checks of encoded PNG and JPEG files before a codec decodes them. libpng and
// libjpeg report damage on stderr and may still return pixels (a truncated JPEG decodes to a
// grey lower half); these checks refuse such files with the byte offset of the damage, so a
// reader never returns silent garbage and nothing but our exception reports the problem.
#include <string>

namespace posemotion::io {

// PNG (by its signature): every chunk's length fits the file, its type is four letters, its
// CRC-32 matches, IHDR comes first and IEND is present. JPEG (by SOI): an end-of-image marker
// follows the last start-of-scan. Other formats pass unchecked. Throws
// std::invalid_argument("<source>: corrupt PNG ... at byte N").
void check_encoded_image(const std::string& bytes, const std::string& source);

}  // namespace posemotion::io
