#include "io/image_check.hpp"

#include <cstdint>
#include <stdexcept>

#include "io/file_bytes.hpp"

namespace posemotion::io {
namespace {

std::uint32_t big_endian_u32(const std::string& b, size_t at) {
  return (std::uint32_t{static_cast<unsigned char>(b[at])} << 24) |
         (std::uint32_t{static_cast<unsigned char>(b[at + 1])} << 16) |
         (std::uint32_t{static_cast<unsigned char>(b[at + 2])} << 8) |
         std::uint32_t{static_cast<unsigned char>(b[at + 3])};
}

bool is_letter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

void check_png(const std::string& b, const std::string& source) {
  const auto fail = [&](size_t at, const std::string& what) {
    throw std::invalid_argument(source + ": corrupt PNG file (" + what + " at byte " + std::to_string(at) + ")");
  };
  size_t at = 8;  // after the signature
  bool first = true;
  while (true) {
    if (b.size() - at < 12) fail(at, "truncated: no IEND chunk");
    const std::uint32_t length = big_endian_u32(b, at);
    const std::string type = b.substr(at + 4, 4);
    for (char c : type)
      if (!is_letter(c)) fail(at + 4, "chunk type " + quoted(type) + " is not four letters");
    if (length > 0x7FFFFFFFu || length > b.size() - at - 12)
      fail(at, "chunk " + type + " of " + std::to_string(length) + " bytes runs past the end of the file");
    if (first && type != "IHDR") fail(at + 4, "first chunk is " + quoted(type) + ", not IHDR");
    first = false;
    const std::uint32_t stored = big_endian_u32(b, at + 8 + length);
    if (crc32(b.data() + at + 4, length + 4) != stored) fail(at, "CRC mismatch in chunk " + type);
    at += 12 + length;
    if (type == "IEND") return;
  }
}

void check_jpeg(const std::string& b, const std::string& source) {
  // Entropy-coded data stuffs every 0xFF with 0x00, so an FF D9 after the last start-of-scan
  // (FF DA) is the end of the image; a file cut short has none.
  const size_t sos = b.rfind("\xFF\xDA");
  const size_t eoi = b.rfind("\xFF\xD9");
  if (sos == std::string::npos)
    throw std::invalid_argument(source + ": corrupt JPEG file (no start-of-scan marker; truncated at byte " +
                                std::to_string(b.size()) + ")");
  if (eoi == std::string::npos || eoi < sos)
    throw std::invalid_argument(source + ": truncated JPEG file (no end-of-image marker after the scan at byte " +
                                std::to_string(sos) + "; the file ends at byte " + std::to_string(b.size()) + ")");
}

}  // namespace

void check_encoded_image(const std::string& bytes, const std::string& source) {
  static const std::string kPng("\x89PNG\r\n\x1a\n", 8);
  if (bytes.compare(0, kPng.size(), kPng) == 0) return check_png(bytes, source);
  if (bytes.size() >= 3 && bytes.compare(0, 3, "\xFF\xD8\xFF") == 0) return check_jpeg(bytes, source);
}

}  // namespace posemotion::io
