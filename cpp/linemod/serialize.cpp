// Persistence of a detector: settings and all template sets in one versioned binary file.
//
// Layout (little-endian):
//   8 bytes  magic "PMLINEMD"
//   u32      format version (1)
//   u64      payload size in bytes
//   u32      CRC-32 (IEEE 802.3, as zlib) of the payload
//   payload  settings, then u32 number of template sets, each with its templates and features.
// Every read is length-checked and every value range-checked: a truncated, bit-flipped or
// foreign file raises std::invalid_argument naming the file and the problem, never a crash.
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "geometry/camera.hpp"
#include "geometry/rigid.hpp"
#include "io/file_bytes.hpp"
#include "linemod/detector.hpp"
#include "linemod/response.hpp"

namespace posemotion::linemod {
namespace {

constexpr char kMagic[8] = {'P', 'M', 'L', 'I', 'N', 'E', 'M', 'D'};
constexpr std::uint32_t kVersion = 1;
constexpr size_t kHeader = 8 + 4 + 8 + 4;

struct Writer {
  std::vector<std::uint8_t> buf;
  template <class T>
  void put(T v) {
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    buf.insert(buf.end(), b, b + sizeof(T));
  }
  void str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    buf.insert(buf.end(), s.begin(), s.end());
  }
};

struct Reader {
  const std::uint8_t* p;
  size_t n, pos = 0;
  std::string source;
  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(source + ": corrupt linemod detector file (" + what + " at byte " +
                                std::to_string(pos + kHeader) + ")");
  }
  template <class T>
  T get(const char* what) {
    if (n - pos < sizeof(T)) fail(std::string("truncated while reading ") + what);
    T v;
    std::memcpy(&v, p + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  int get_int(const char* what, int lo, int hi) {
    const std::int32_t v = get<std::int32_t>(what);
    if (v < lo || v > hi) fail(std::string(what) + " " + std::to_string(v) + " out of range");
    return v;
  }
  std::string str(const char* what, size_t max_len) {
    const std::uint32_t len = get<std::uint32_t>(what);
    if (len > max_len || len > n - pos) fail(std::string("bad length of ") + what);
    std::string s(reinterpret_cast<const char*>(p + pos), len);
    pos += len;
    return s;
  }
};

}  // namespace

std::vector<std::uint8_t> Detector::serialize() const {
  Writer w;
  const Settings& s = settings_;
  w.put<std::uint8_t>(static_cast<std::uint8_t>(s.modalities.size()));
  for (Modality m : s.modalities) w.put<std::uint8_t>(static_cast<std::uint8_t>(m));
  w.put<std::uint8_t>(static_cast<std::uint8_t>(s.T.size()));
  for (int t : s.T) w.put<std::int32_t>(t);
  w.put<std::int32_t>(s.num_features);
  w.put<std::int32_t>(s.min_features);
  w.put<float>(s.weak_threshold);
  w.put<float>(s.strong_threshold);
  w.put<std::int32_t>(s.max_depth_mm);
  w.put<std::int32_t>(s.depth_jump_mm);
  w.put<std::uint8_t>(s.opencv_parity ? 1 : 0);
  w.put<std::int32_t>(s.num_threads);
  w.put<float>(s.nms_iou);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(sets_.size()));
  for (const TemplateSet& ts : sets_) {
    w.str(ts.class_id);
    w.put<std::int32_t>(ts.offset_x);
    w.put<std::int32_t>(ts.offset_y);
    w.put<std::int32_t>(ts.width);
    w.put<std::int32_t>(ts.height);
    w.put<std::uint8_t>(ts.has_pose ? 1 : 0);
    for (int i = 0; i < 16; ++i) w.put<double>(ts.T_cam_obj(i / 4, i % 4));
    w.put<std::uint8_t>(ts.has_K ? 1 : 0);
    for (int i = 0; i < 9; ++i) w.put<double>(ts.K(i / 3, i % 3));
    w.put<std::uint32_t>(static_cast<std::uint32_t>(ts.templates.size()));
    for (const Template& t : ts.templates) {
      w.put<std::uint8_t>(static_cast<std::uint8_t>(t.modality));
      w.put<std::int32_t>(t.level);
      w.put<std::int32_t>(t.width);
      w.put<std::int32_t>(t.height);
      w.put<std::uint32_t>(static_cast<std::uint32_t>(t.features.size()));
      for (const Feature& f : t.features) {
        w.put<std::int32_t>(f.x);
        w.put<std::int32_t>(f.y);
        w.put<std::uint8_t>(static_cast<std::uint8_t>(f.label));
        w.put<float>(f.angle);
        w.put<std::int32_t>(f.depth_mm);
      }
    }
  }
  std::vector<std::uint8_t> out(kMagic, kMagic + 8);
  Writer h;
  h.put<std::uint32_t>(kVersion);
  h.put<std::uint64_t>(w.buf.size());
  h.put<std::uint32_t>(io::crc32(w.buf.data(), w.buf.size()));
  out.insert(out.end(), h.buf.begin(), h.buf.end());
  out.insert(out.end(), w.buf.begin(), w.buf.end());
  return out;
}

Detector Detector::deserialize(const std::uint8_t* data, size_t size, const std::string& source) {
  if (size < kHeader || std::memcmp(data, kMagic, 8) != 0)
    throw std::invalid_argument(source +
                                ": not a posemotion linemod detector file (bad magic or shorter than its header)");
  std::uint32_t version;
  std::uint64_t payload;
  std::uint32_t crc;
  std::memcpy(&version, data + 8, 4);
  std::memcpy(&payload, data + 12, 8);
  std::memcpy(&crc, data + 20, 4);
  if (version != kVersion)
    throw std::invalid_argument(source + ": unsupported linemod file version " + std::to_string(version) +
                                " (this build reads version " + std::to_string(kVersion) + ")");
  if (payload != size - kHeader)
    throw std::invalid_argument(source + ": truncated or padded linemod file (header says " + std::to_string(payload) +
                                " payload bytes, file has " + std::to_string(size - kHeader) + ")");
  if (io::crc32(data + kHeader, payload) != crc)
    throw std::invalid_argument(source + ": linemod file checksum mismatch (corrupt file)");
  Reader r{data + kHeader, static_cast<size_t>(payload), 0, source};
  Settings s;
  const int nm = r.get<std::uint8_t>("number of modalities");
  if (nm < 1 || nm > 3) r.fail("number of modalities");
  s.modalities.clear();
  for (int i = 0; i < nm; ++i) {
    const int m = r.get<std::uint8_t>("modality");
    if (m > 2) r.fail("modality code");
    s.modalities.push_back(static_cast<Modality>(m));
  }
  const int nT = r.get<std::uint8_t>("number of pyramid levels");
  if (nT < 1 || nT > 4) r.fail("number of pyramid levels");
  s.T.clear();
  for (int i = 0; i < nT; ++i) s.T.push_back(r.get_int("T", 1, 16));
  s.num_features = r.get_int("num_features", 1, 8191);
  s.min_features = r.get_int("min_features", 0, 8191);
  s.weak_threshold = r.get<float>("weak_threshold");
  s.strong_threshold = r.get<float>("strong_threshold");
  s.max_depth_mm = r.get_int("max_depth_mm", 1, 1 << 20);
  s.depth_jump_mm = r.get_int("depth_jump_mm", 1, 1 << 20);
  s.opencv_parity = r.get<std::uint8_t>("opencv_parity") != 0;
  s.num_threads = r.get_int("num_threads", 1, 256);
  s.nms_iou = r.get<float>("nms_iou");
  Detector det = [&] {
    try {
      return Detector(s);
    } catch (const std::invalid_argument& e) {
      r.fail(std::string("settings: ") + e.what());
    }
  }();
  const std::uint32_t nsets = r.get<std::uint32_t>("number of template sets");
  const size_t L = s.T.size(), M = s.modalities.size();
  constexpr int kMaxExtent = 1 << 16;
  for (std::uint32_t k = 0; k < nsets; ++k) {
    TemplateSet ts;
    ts.class_id = r.str("class_id", kMaxClassIdBytes);
    if (const std::string why = class_id_problem(ts.class_id); !why.empty()) r.fail("class_id " + why);
    ts.offset_x = r.get_int("offset_x", 0, kMaxExtent);
    ts.offset_y = r.get_int("offset_y", 0, kMaxExtent);
    ts.width = r.get_int("width", 0, kMaxExtent);
    ts.height = r.get_int("height", 0, kMaxExtent);
    ts.has_pose = r.get<std::uint8_t>("has_pose") != 0;
    for (int i = 0; i < 16; ++i) ts.T_cam_obj(i / 4, i % 4) = r.get<double>("T_cam_obj");
    ts.has_K = r.get<std::uint8_t>("has_K") != 0;
    for (int i = 0; i < 9; ++i) ts.K(i / 3, i % 3) = r.get<double>("K");
    if (!ts.T_cam_obj.allFinite() || !ts.K.allFinite()) r.fail("non-finite pose or K");
    // A set must satisfy what add_template checks: a rigid pose in front of the camera, and
    // intrinsics of a pinhole camera.
    if (ts.has_pose) {
      try {
        validate_template_pose(ts.T_cam_obj);
      } catch (const std::invalid_argument& e) {
        r.fail(e.what());
      }
    }
    if (ts.has_K) {
      try {
        geometry::validate_intrinsics(ts.K, "K");
      } catch (const std::invalid_argument& e) {
        r.fail(e.what());
      }
    }
    const std::uint32_t nt = r.get<std::uint32_t>("number of templates");
    if (nt != L * M) r.fail("number of templates");
    std::vector<int> per_level(L, 0);
    for (std::uint32_t i = 0; i < nt; ++i) {
      Template t;
      const int m = r.get<std::uint8_t>("template modality");
      if (m != static_cast<int>(s.modalities[i % M])) r.fail("template modality");
      t.modality = static_cast<Modality>(m);
      t.level = r.get_int("template level", 0, 3);
      if (t.level != static_cast<int>(i / M)) r.fail("template level");
      t.width = r.get_int("template width", 0, kMaxExtent);
      t.height = r.get_int("template height", 0, kMaxExtent);
      if (t.width != (ts.width >> t.level) || t.height != (ts.height >> t.level)) r.fail("template size");
      const std::uint32_t nf = r.get<std::uint32_t>("number of features");
      if (nf == 0 || nf > 8191) r.fail("number of features");
      per_level[t.level] += static_cast<int>(nf);
      const int nl = modality_num_labels(t.modality);
      for (std::uint32_t j = 0; j < nf; ++j) {
        Feature f;
        f.x = r.get_int("feature x", 0, t.width);
        f.y = r.get_int("feature y", 0, t.height);
        f.label = r.get<std::uint8_t>("feature label");
        if (f.label >= nl) r.fail("feature label");
        f.angle = r.get<float>("feature angle");
        if (!std::isfinite(f.angle)) r.fail("non-finite feature angle");
        f.depth_mm = r.get_int("feature depth", 0, 65535);
        t.features.push_back(f);
      }
      ts.templates.push_back(std::move(t));
    }
    for (int total : per_level)
      if (total * 8 > 65535) r.fail("too many features for 16-bit accumulation");
    det.add_loaded_set(std::move(ts));
  }
  if (r.pos != r.n) r.fail("trailing bytes");
  return det;
}

void Detector::save(const std::string& path) const {
  const std::vector<std::uint8_t> bytes = serialize();
  io::write_file_atomically(path, reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

Detector Detector::load(const std::string& path) {
  const std::string bytes = io::read_file_bytes(path);
  return deserialize(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), path);
}

}  // namespace posemotion::linemod
