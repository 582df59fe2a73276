#include "io/pcd_header.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "io/file_bytes.hpp"

namespace posemotion::io {
namespace {

constexpr size_t kMaxHeaderBytes = 64 * 1024;
constexpr size_t kMaxFields = 1024;
constexpr int kMaxCount = 1 << 16;

// One line of the file: [begin, end) without its line break.
struct Line {
  size_t begin = 0, end = 0;
};

class Parser {
 public:
  Parser(const std::string& bytes, const std::string& source) : b_(bytes), source_(source) {}

  [[noreturn]] void fail(size_t offset, const std::string& what) const {
    throw std::invalid_argument(source_ + ": corrupt PCD file (" + what + " at byte " + std::to_string(offset) + ")");
  }

  // Next line starting at pos_ (false at the end of the file).
  bool next_line(Line& line) {
    if (pos_ >= b_.size()) return false;
    const size_t nl = b_.find('\n', pos_);
    line.begin = pos_;
    line.end = nl == std::string::npos ? b_.size() : nl;
    pos_ = nl == std::string::npos ? b_.size() : nl + 1;
    if (line.end > line.begin && b_[line.end - 1] == '\r') --line.end;
    return true;
  }

  // Whitespace-separated tokens of a line with the offset of each.
  std::vector<std::pair<std::string, size_t>> tokens(const Line& line) const {
    std::vector<std::pair<std::string, size_t>> out;
    size_t i = line.begin;
    while (i < line.end) {
      while (i < line.end && (b_[i] == ' ' || b_[i] == '\t')) ++i;
      const size_t start = i;
      while (i < line.end && b_[i] != ' ' && b_[i] != '\t') ++i;
      if (i > start) out.emplace_back(b_.substr(start, i - start), start);
    }
    return out;
  }

  size_t unsigned_value(const std::pair<std::string, size_t>& tok, const char* what, size_t max) const {
    const std::string& s = tok.first;
    if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos)
      fail(tok.second, std::string(what) + " is not a non-negative integer: " + quoted(s));
    const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
    if (v > max) fail(tok.second, std::string(what) + " " + s + " exceeds " + std::to_string(max));
    return static_cast<size_t>(v);
  }

  size_t pos() const { return pos_; }
  const std::string& bytes() const { return b_; }

 private:
  const std::string& b_;
  const std::string& source_;
  size_t pos_ = 0;
};

bool is_number(const std::string& s) {
  errno = 0;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && !s.empty();
}

void check_ascii_data(Parser& p, const PcdHeader& h) {
  size_t elements = 0;
  for (const PcdField& f : h.fields) elements += static_cast<size_t>(f.count);
  size_t rows = 0;
  Line line;
  while (rows < h.points && p.next_line(line)) {
    const auto toks = p.tokens(line);
    if (toks.empty()) continue;  // blank lines are skipped by PCL too
    if (toks.size() != elements)
      p.fail(line.begin, "point " + std::to_string(rows) + " has " + std::to_string(toks.size()) +
                             " values, the header " + "declares " + std::to_string(elements));
    for (const auto& t : toks)
      if (!is_number(t.first))
        p.fail(t.second, "point " + std::to_string(rows) + " holds a non-number " + quoted(t.first));
    ++rows;
  }
  if (rows < h.points)
    p.fail(p.bytes().size(),
           "truncated: " + std::to_string(rows) + " of " + std::to_string(h.points) + " points present");
}

}  // namespace

PcdHeader check_pcd(const std::string& bytes, const std::string& source, size_t max_points) {
  Parser p(bytes, source);
  PcdHeader h;
  if (bytes.empty()) p.fail(0, "empty file");
  std::vector<std::string> names;
  std::vector<std::pair<std::string, size_t>> sizes, types, counts;
  bool have_width = false, have_height = false, have_points = false;
  size_t fields_at = 0;
  Line line;
  while (h.data.empty()) {
    if (p.pos() >= kMaxHeaderBytes) p.fail(p.pos(), "no DATA line in the first 64 KiB (not a PCD file?)");
    if (!p.next_line(line)) p.fail(bytes.size(), "header ends without a DATA line");
    for (size_t i = line.begin; i < line.end; ++i) {
      const auto c = static_cast<unsigned char>(bytes[i]);
      if (c == 0 || c >= 0x80 || (c < 0x20 && c != '\t')) p.fail(i, "binary byte in the header (not a PCD file?)");
    }
    auto toks = p.tokens(line);
    // PCL's header parser crashes on a line of only blanks (found by fuzzing), so blank lines
    // are refused; comments are fine.
    if (toks.empty()) p.fail(line.begin, "blank line in the header");
    if (toks[0].first[0] == '#') continue;
    const std::string key = toks[0].first;
    const size_t at = toks[0].second;
    toks.erase(toks.begin());
    if (key == "VERSION") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      if (toks.empty() || toks.size() > kMaxFields)
        p.fail(at, "FIELDS lists " + std::to_string(toks.size()) + " fields");
      fields_at = at;
      names.clear();
      for (const auto& t : toks) names.push_back(t.first);
    } else if (key == "SIZE") {
      sizes = toks;
    } else if (key == "TYPE") {
      types = toks;
    } else if (key == "COUNT") {
      counts = toks;
    } else if (key == "WIDTH" && toks.size() == 1) {
      h.width = p.unsigned_value(toks[0], "WIDTH", max_points);
      have_width = true;
    } else if (key == "HEIGHT" && toks.size() == 1) {
      h.height = p.unsigned_value(toks[0], "HEIGHT", max_points);
      have_height = true;
    } else if (key == "POINTS" && toks.size() == 1) {
      h.points = p.unsigned_value(toks[0], "POINTS", max_points);
      have_points = true;
    } else if (key == "VIEWPOINT") {
      if (toks.size() != 7) p.fail(at, "VIEWPOINT needs 7 numbers");
      for (const auto& t : toks)
        if (!is_number(t.first)) p.fail(t.second, "VIEWPOINT holds a non-number " + quoted(t.first));
    } else if (key == "DATA" && toks.size() == 1) {
      h.data = toks[0].first;
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
        p.fail(toks[0].second, "unknown DATA encoding " + quoted(h.data));
    } else {
      p.fail(at, "unexpected header line " + quoted(bytes.substr(line.begin, line.end - line.begin)));
    }
  }
  h.data_offset = p.pos();
  const size_t data_line = line.begin;
  if (names.empty()) p.fail(data_line, "no FIELDS line");
  if (sizes.size() != names.size() || types.size() != names.size())
    p.fail(fields_at, "FIELDS, SIZE and TYPE list " + std::to_string(names.size()) + ", " +
                          std::to_string(sizes.size()) + " and " + std::to_string(types.size()) + " entries");
  if (!counts.empty() && counts.size() != names.size())
    p.fail(fields_at,
           "COUNT lists " + std::to_string(counts.size()) + " entries for " + std::to_string(names.size()) + " fields");
  for (size_t i = 0; i < names.size(); ++i) {
    PcdField f;
    f.name = names[i];
    f.size = static_cast<int>(p.unsigned_value(sizes[i], "SIZE", 8));
    if (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8)
      p.fail(sizes[i].second,
             "SIZE of field " + quoted(f.name) + " is " + std::to_string(f.size) + ", not 1, 2, 4 or 8");
    if (types[i].first.size() != 1 || std::strchr("FIU", types[i].first[0]) == nullptr)
      p.fail(types[i].second, "TYPE of field " + quoted(f.name) + " is " + quoted(types[i].first) + ", not F, I or U");
    f.type = types[i].first[0];
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      p.fail(types[i].second, "float field " + quoted(f.name) + " of size " + std::to_string(f.size));
    f.count = counts.empty() ? 1 : static_cast<int>(p.unsigned_value(counts[i], "COUNT", kMaxCount));
    if (f.count < 1) p.fail(counts[i].second, "COUNT of field " + quoted(f.name) + " is 0");
    h.point_bytes += static_cast<size_t>(f.size) * static_cast<size_t>(f.count);
    h.fields.push_back(f);
  }
  for (const char* axis : {"x", "y", "z"}) {
    int found = 0;
    for (const PcdField& f : h.fields) found += f.name == axis;
    if (found != 1) p.fail(fields_at, std::string("field ") + axis + (found ? " appears twice" : " is missing"));
  }
  // PCL's writer always writes all three; its reader mis-sizes its buffers without them
  // (a file without POINTS crashed it in fuzzing), so none may be missing.
  if (!have_width) p.fail(data_line, "no WIDTH line");
  if (!have_height) p.fail(data_line, "no HEIGHT line");
  if (!have_points) p.fail(data_line, "no POINTS line");
  if (h.width == 0 || h.height == 0 || h.width > max_points / h.height || h.points != h.width * h.height)
    p.fail(data_line, "POINTS " + std::to_string(h.points) + " does not equal WIDTH " + std::to_string(h.width) +
                          " x HEIGHT " + std::to_string(h.height) + " (or is 0)");
  const size_t remaining = bytes.size() - h.data_offset;
  if (h.data == "binary") {
    const size_t need = h.points * h.point_bytes;
    if (remaining < need)
      p.fail(bytes.size(), "truncated: the data needs " + std::to_string(need) +
                               " bytes after the header, the file has " + std::to_string(remaining));
  } else if (h.data == "binary_compressed") {
    if (remaining < 8) p.fail(bytes.size(), "truncated before the compressed sizes");
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, bytes.data() + h.data_offset, 4);
    std::memcpy(&uncompressed, bytes.data() + h.data_offset + 4, 4);
    if (uncompressed != h.points * h.point_bytes)
      p.fail(h.data_offset + 4, "uncompressed size " + std::to_string(uncompressed) +
                                    " is not POINTS x point size = " + std::to_string(h.points * h.point_bytes));
    if (compressed == 0 || compressed > remaining - 8)
      p.fail(h.data_offset, "compressed size " + std::to_string(compressed) + " does not fit the " +
                                std::to_string(remaining - 8) + " bytes that follow");
  } else {
    check_ascii_data(p, h);
  }
  return h;
}

}  // namespace posemotion::io
