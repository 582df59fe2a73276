// cv::linemod's YAML layout (see opencv_yaml.hpp). Files are composed in memory with
// cv::FileStorage and written with checked streams (FileStorage reports no write errors); every
// value read is type- and range-checked, so a malformed file raises std::invalid_argument naming
// the file and the node, never a crash inside the engine.
#include "linemod/opencv_yaml.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <utility>

#include "geometry/rigid.hpp"
#include "io/file_bytes.hpp"

namespace posemotion::linemod {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGradientName = "ColorGradient";  // OpenCV's ColorGradient::name()
constexpr const char* kNormalName = "DepthNormal";
constexpr const char* kClassPrefix = "templates_";
constexpr int kVersion = 1;  // of the `posemotion` keys
constexpr int kMaxExtent = 1 << 16;
constexpr int kMaxFeatures = 63;  // OpenCV asserts at most 63 features per template when matching
constexpr int kGradientLabels = 8;

const char* const kNotRepresentable =
    "posemotion's depth_normal quantizes normals with the camera intrinsics into 9 labels, OpenCV's DepthNormal "
    "with a fixed focal length into 8, so the templates do not convert";

// ---- writing ----

void write_file(const std::string& path, const std::string& text) { io::write_file_atomically(path, text); }

cv::FileStorage memory_yaml() {
  return cv::FileStorage(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
}

template <class T>
void flow_list(cv::FileStorage& out, const std::string& name, const T* values, size_t n) {
  out.startWriteStruct(name, cv::FileNode::SEQ | cv::FileNode::FLOW);
  for (size_t i = 0; i < n; ++i) cv::writeScalar(out, values[i]);
  out.endWriteStruct();
}

std::string detector_yaml(const Detector& det) {
  const Settings& s = det.settings();
  cv::FileStorage out = memory_yaml();
  cv::write(out, "pyramid_levels", static_cast<int>(s.T.size()));
  flow_list(out, "T", s.T.data(), s.T.size());
  out.startWriteStruct("modalities", cv::FileNode::SEQ);
  out.startWriteStruct("", cv::FileNode::MAP);
  cv::write(out, "type", std::string(kGradientName));
  cv::write(out, "weak_threshold", s.weak_threshold);
  cv::write(out, "num_features", s.num_features);
  cv::write(out, "strong_threshold", s.strong_threshold);
  out.endWriteStruct();
  out.endWriteStruct();
  out.startWriteStruct("posemotion", cv::FileNode::MAP);
  cv::write(out, "version", kVersion);
  out.startWriteStruct("class_ids", cv::FileNode::SEQ);
  for (const std::string& c : det.class_ids()) cv::writeScalar(out, c);
  out.endWriteStruct();
  cv::write(out, "min_features", s.min_features);
  cv::write(out, "nms_iou", s.nms_iou);
  cv::write(out, "num_threads", s.num_threads);
  out.endWriteStruct();
  return out.releaseAndGetString();
}

std::string class_yaml(const Detector& det, const std::string& class_id) {
  const Settings& s = det.settings();
  cv::FileStorage out = memory_yaml();
  cv::write(out, "class_id", class_id);
  out.startWriteStruct("modalities", cv::FileNode::SEQ | cv::FileNode::FLOW);
  cv::writeScalar(out, std::string(kGradientName));
  out.endWriteStruct();
  cv::write(out, "pyramid_levels", static_cast<int>(s.T.size()));
  out.startWriteStruct("template_pyramids", cv::FileNode::SEQ);
  int within_class = 0;
  for (int id = 0; id < det.num_templates(); ++id) {
    const TemplateSet& ts = det.template_set(id);
    if (ts.class_id != class_id) continue;
    out.startWriteStruct("", cv::FileNode::MAP);
    cv::write(out, "template_id", within_class++);
    out.startWriteStruct("templates", cv::FileNode::SEQ);
    for (const Template& t : ts.templates) {
      out.startWriteStruct("", cv::FileNode::MAP);
      cv::write(out, "width", t.width);
      cv::write(out, "height", t.height);
      cv::write(out, "pyramid_level", t.level);
      out.startWriteStruct("features", cv::FileNode::SEQ);
      for (const Feature& f : t.features) {
        const int xyl[3] = {f.x, f.y, f.label};
        flow_list(out, "", xyl, 3);
      }
      out.endWriteStruct();
      out.endWriteStruct();
    }
    out.endWriteStruct();
    out.startWriteStruct("posemotion", cv::FileNode::MAP);
    cv::write(out, "template_id", id);
    const int offset[2] = {ts.offset_x, ts.offset_y};
    flow_list(out, "offset", offset, 2);
    if (ts.has_pose) {
      double v[16];
      for (int i = 0; i < 16; ++i) v[i] = ts.T_cam_obj(i / 4, i % 4);
      flow_list(out, "T_cam_obj", v, 16);
    }
    if (ts.has_K) {
      double v[9];
      for (int i = 0; i < 9; ++i) v[i] = ts.K(i / 3, i % 3);
      flow_list(out, "K", v, 9);
    }
    out.startWriteStruct("angle", cv::FileNode::SEQ);
    for (const Template& t : ts.templates) {
      std::vector<float> a;
      for (const Feature& f : t.features) a.push_back(f.angle);
      flow_list(out, "", a.data(), a.size());
    }
    out.endWriteStruct();
    out.startWriteStruct("depth_mm", cv::FileNode::SEQ);
    for (const Template& t : ts.templates) {
      std::vector<int> d;
      for (const Feature& f : t.features) d.push_back(f.depth_mm);
      flow_list(out, "", d.data(), d.size());
    }
    out.endWriteStruct();
    out.endWriteStruct();  // posemotion
    out.endWriteStruct();  // template pyramid
  }
  out.endWriteStruct();
  return out.releaseAndGetString();
}

// ---- reading ----

// Checked access to the nodes of one file; every failure names the file and the node's path.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw std::invalid_argument(file_ + ": " + (where.empty() ? "" : where + ": ") + what);
  }

  cv::FileNode key(const cv::FileNode& map, const std::string& where, const char* name) const {
    const cv::FileNode n = map[name];
    if (n.isNone()) fail(join(where, name), "missing");
    return n;
  }
  cv::FileNode map(const cv::FileNode& n, const std::string& where) const {
    if (!n.isMap()) fail(where, "expected a map");
    return n;
  }
  cv::FileNode seq(const cv::FileNode& n, const std::string& where, size_t lo, size_t hi) const {
    if (!n.isSeq()) fail(where, "expected a list");
    if (n.size() < lo || n.size() > hi)
      fail(where, "expected " + range(static_cast<long>(lo), static_cast<long>(hi)) + " entries, got " +
                      std::to_string(n.size()));
    return n;
  }
  int integer(const cv::FileNode& n, const std::string& where, int lo, int hi) const {
    if (!n.isInt()) fail(where, "expected an integer");
    const int v = static_cast<int>(n);
    if (v < lo || v > hi) fail(where, std::to_string(v) + " out of range " + range(lo, hi));
    return v;
  }
  double real(const cv::FileNode& n, const std::string& where) const {
    if (!n.isReal() && !n.isInt()) fail(where, "expected a number");
    const double v = n.real();
    if (!std::isfinite(v)) fail(where, "not finite");
    return v;
  }
  std::string text(const cv::FileNode& n, const std::string& where) const {
    if (!n.isString()) fail(where, "expected a string");
    return n.string();
  }
  template <int R, int C>
  Eigen::Matrix<double, R, C> matrix(const cv::FileNode& n, const std::string& where) const {
    seq(n, where, R * C, R * C);
    Eigen::Matrix<double, R, C> m;
    for (int i = 0; i < R * C; ++i) m(i / C, i % C) = real(n[i], at(where, i));
    return m;
  }

  static std::string join(const std::string& where, const std::string& name) {
    return where.empty() ? name : where + "." + name;
  }
  static std::string at(const std::string& where, size_t i) { return where + "[" + std::to_string(i) + "]"; }

 private:
  static std::string range(long lo, long hi) { return std::to_string(lo) + ".." + std::to_string(hi); }
  std::string file_;
};

// Opens a YAML file for reading; parse errors of cv::FileStorage become the reader's failures.
cv::FileStorage open_yaml(const Reader& r) {
  io::require_readable_file(r.file());
  cv::FileStorage in;
  try {
    in.open(r.file(), cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    r.fail("", "not a valid YAML file (" + e.err + ")");
  }
  if (!in.isOpened()) r.fail("", "not a valid YAML file");
  if (!in.root().isMap()) r.fail("", "expected a map at the top level");
  return in;
}

struct DetectorFile {
  Settings settings;
  std::optional<std::vector<std::string>> class_ids;  // posemotion's class order, when saved
};

DetectorFile read_detector(const Reader& r) {
  cv::FileStorage in = open_yaml(r);
  const cv::FileNode root = in.root();
  DetectorFile out;
  Settings& s = out.settings;
  s.opencv_parity = true;
  const int levels = r.integer(r.key(root, "", "pyramid_levels"), "pyramid_levels", 1, 4);
  const cv::FileNode T = r.seq(r.key(root, "", "T"), "T", levels, levels);
  s.T.clear();
  for (int l = 0; l < levels; ++l) s.T.push_back(r.integer(T[l], Reader::at("T", l), 1, 16));
  const cv::FileNode mods = r.seq(r.key(root, "", "modalities"), "modalities", 1, 8);
  s.modalities.clear();
  for (size_t i = 0; i < mods.size(); ++i) {
    const std::string where = Reader::at("modalities", i);
    const cv::FileNode m = r.map(mods[static_cast<int>(i)], where);
    const std::string type = r.text(r.key(m, where, "type"), Reader::join(where, "type"));
    if (type == kNormalName) r.fail(where, std::string("modality DepthNormal is not supported: ") + kNotRepresentable);
    if (type != kGradientName)
      r.fail(where, "unknown modality '" + type + "' (cv::linemod has ColorGradient and DepthNormal)");
    s.modalities.push_back(Modality::ColorGradient);
    s.weak_threshold = static_cast<float>(r.real(r.key(m, where, "weak_threshold"), where + ".weak_threshold"));
    s.num_features = r.integer(r.key(m, where, "num_features"), where + ".num_features", 1, kMaxFeatures);
    s.strong_threshold = static_cast<float>(r.real(r.key(m, where, "strong_threshold"), where + ".strong_threshold"));
  }
  const cv::FileNode pm = root["posemotion"];
  if (!pm.isNone()) {
    r.map(pm, "posemotion");
    const int version = r.integer(r.key(pm, "posemotion", "version"), "posemotion.version", 1, 1 << 30);
    if (version > kVersion)
      r.fail("posemotion.version", "version " + std::to_string(version) + " is newer than this build reads (" +
                                       std::to_string(kVersion) + ")");
    const cv::FileNode ids = r.seq(r.key(pm, "posemotion", "class_ids"), "posemotion.class_ids", 0, 1 << 20);
    out.class_ids.emplace();
    for (size_t i = 0; i < ids.size(); ++i)
      out.class_ids->push_back(r.text(ids[static_cast<int>(i)], Reader::at("posemotion.class_ids", i)));
    if (!pm["min_features"].isNone())
      s.min_features = r.integer(pm["min_features"], "posemotion.min_features", 0, kMaxFeatures);
    if (!pm["nms_iou"].isNone()) s.nms_iou = static_cast<float>(r.real(pm["nms_iou"], "posemotion.nms_iou"));
    if (!pm["num_threads"].isNone()) s.num_threads = r.integer(pm["num_threads"], "posemotion.num_threads", 1, 256);
  }
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    r.fail("", std::string("settings: ") + e.what());
  }
  return out;
}

// One template pyramid of a class file, with the global id posemotion saved for it (if any).
struct LoadedSet {
  TemplateSet set;
  std::optional<int> global_id;
};

LoadedSet read_pyramid(const Reader& r, const cv::FileNode& node, const std::string& where, const Settings& s,
                       const std::string& class_id) {
  const size_t L = s.T.size(), M = s.modalities.size();
  r.map(node, where);
  LoadedSet out;
  TemplateSet& ts = out.set;
  ts.class_id = class_id;
  const std::string tw = Reader::join(where, "templates");
  const cv::FileNode templates = r.seq(r.key(node, where, "templates"), tw, L * M, L * M);
  for (size_t i = 0; i < L * M; ++i) {
    const std::string w = Reader::at(tw, i);
    const cv::FileNode tn = r.map(templates[static_cast<int>(i)], w);
    Template t;
    t.modality = s.modalities[i % M];
    t.level = r.integer(r.key(tn, w, "pyramid_level"), w + ".pyramid_level", 0, 3);
    if (t.level != static_cast<int>(i / M))
      r.fail(w + ".pyramid_level", "expected " + std::to_string(i / M) + " (templates ordered by level)");
    t.width = r.integer(r.key(tn, w, "width"), w + ".width", 0, kMaxExtent);
    t.height = r.integer(r.key(tn, w, "height"), w + ".height", 0, kMaxExtent);
    if (i == 0) {
      ts.width = t.width;
      ts.height = t.height;
    } else if (t.width != (ts.width >> t.level) || t.height != (ts.height >> t.level)) {
      r.fail(w, "size " + std::to_string(t.width) + "x" + std::to_string(t.height) + " is not level 0's " +
                    std::to_string(ts.width) + "x" + std::to_string(ts.height) + " halved " + std::to_string(t.level) +
                    " times");
    }
    const std::string fw = w + ".features";
    const cv::FileNode feats = r.seq(r.key(tn, w, "features"), fw, 1, kMaxFeatures);
    for (size_t j = 0; j < feats.size(); ++j) {
      const std::string w3 = Reader::at(fw, j);
      const cv::FileNode xyl = r.seq(feats[static_cast<int>(j)], w3, 3, 3);
      Feature f;
      f.x = r.integer(xyl[0], w3 + " x", 0, t.width);
      f.y = r.integer(xyl[1], w3 + " y", 0, t.height);
      f.label = r.integer(xyl[2], w3 + " label", 0, kGradientLabels - 1);
      t.features.push_back(f);
    }
    ts.templates.push_back(std::move(t));
  }
  const cv::FileNode pm = node["posemotion"];
  if (pm.isNone()) return out;
  const std::string pw = Reader::join(where, "posemotion");
  r.map(pm, pw);
  out.global_id = r.integer(r.key(pm, pw, "template_id"), pw + ".template_id", 0, 1 << 30);
  const cv::FileNode off = r.seq(r.key(pm, pw, "offset"), pw + ".offset", 2, 2);
  ts.offset_x = r.integer(off[0], pw + ".offset[0]", 0, kMaxExtent);
  ts.offset_y = r.integer(off[1], pw + ".offset[1]", 0, kMaxExtent);
  if (!pm["T_cam_obj"].isNone()) {
    ts.T_cam_obj = r.matrix<4, 4>(pm["T_cam_obj"], pw + ".T_cam_obj");
    try {
      geometry::validate_rigid(ts.T_cam_obj, "T_cam_obj");  // rejects; the file's values are kept as saved
    } catch (const std::invalid_argument& e) {
      r.fail(pw + ".T_cam_obj", e.what());
    }
    ts.has_pose = true;
  }
  if (!pm["K"].isNone()) {
    ts.K = r.matrix<3, 3>(pm["K"], pw + ".K");
    ts.has_K = true;
  }
  const char* per_feature[2] = {"angle", "depth_mm"};
  for (int k = 0; k < 2; ++k) {
    const cv::FileNode lists = pm[per_feature[k]];
    if (lists.isNone()) continue;
    const std::string lw = pw + "." + per_feature[k];
    r.seq(lists, lw, L * M, L * M);
    for (size_t i = 0; i < L * M; ++i) {
      std::vector<Feature>& fs = ts.templates[i].features;
      const cv::FileNode values = r.seq(lists[static_cast<int>(i)], Reader::at(lw, i), fs.size(), fs.size());
      for (size_t j = 0; j < fs.size(); ++j) {
        const std::string vw = Reader::at(Reader::at(lw, i), j);
        if (k == 0) fs[j].angle = static_cast<float>(r.real(values[static_cast<int>(j)], vw));
        else fs[j].depth_mm = r.integer(values[static_cast<int>(j)], vw, 0, 65535);
      }
    }
  }
  return out;
}

std::vector<LoadedSet> read_class(const Reader& r, const Settings& s, const std::string& class_id) {
  cv::FileStorage in = open_yaml(r);
  const cv::FileNode root = in.root();
  const std::string id = r.text(r.key(root, "", "class_id"), "class_id");
  if (id != class_id) r.fail("class_id", "'" + id + "' differs from the expected '" + class_id + "'");
  const cv::FileNode mods = r.seq(r.key(root, "", "modalities"), "modalities", 1, 8);
  if (mods.size() != s.modalities.size())
    r.fail("modalities",
           std::to_string(mods.size()) + " modalities, the detector has " + std::to_string(s.modalities.size()));
  for (size_t i = 0; i < mods.size(); ++i) {
    const std::string name = r.text(mods[static_cast<int>(i)], Reader::at("modalities", i));
    if (name != kGradientName) r.fail(Reader::at("modalities", i), "'" + name + "' differs from the detector's");
  }
  r.integer(r.key(root, "", "pyramid_levels"), "pyramid_levels", static_cast<int>(s.T.size()),
            static_cast<int>(s.T.size()));
  const cv::FileNode pyramids = r.seq(r.key(root, "", "template_pyramids"), "template_pyramids", 0, 1 << 20);
  std::vector<LoadedSet> out;
  for (size_t k = 0; k < pyramids.size(); ++k) {
    const std::string where = Reader::at("template_pyramids", k);
    const cv::FileNode node = r.map(pyramids[static_cast<int>(k)], where);
    // OpenCV numbers the templates of a class 0, 1, ... in file order and asserts it on reading.
    r.integer(r.key(node, where, "template_id"), where + ".template_id", static_cast<int>(k), static_cast<int>(k));
    out.push_back(read_pyramid(r, node, where, s, class_id));
  }
  return out;
}

// The class file of `class_id`: templates_<id>.yml, else templates_<id>.yml.gz (OpenCV's default).
std::string class_path(const fs::path& dir, const std::string& class_id) {
  const fs::path yml = dir / opencv_class_file(class_id);
  const fs::path gz = fs::path(yml.string() + ".gz");
  return !fs::exists(yml) && fs::exists(gz) ? gz.string() : yml.string();
}

// Classes of a directory without a saved class list: every templates_*.yml(.gz), sorted by class
// id as OpenCV's classIds() are.
std::vector<std::string> discover_classes(const fs::path& dir) {
  std::map<std::string, std::string> found;  // class id -> file name
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file(ec)) continue;
    const std::string name = e.path().filename().string();
    if (name.rfind(kClassPrefix, 0) != 0) continue;
    std::string id;
    for (const char* suffix : {".yml", ".yml.gz"}) {
      const size_t n = std::strlen(suffix), p = std::strlen(kClassPrefix);
      if (name.size() > n + p && name.compare(name.size() - n, n, suffix) == 0)
        id = name.substr(p, name.size() - n - p);
    }
    if (id.empty()) continue;
    const auto [it, added] = found.emplace(id, name);
    if (!added)
      throw std::invalid_argument((dir / name).string() + ": class '" + id + "' also has " + it->second +
                                  " (keep one of them)");
  }
  if (ec) throw std::invalid_argument(dir.string() + ": cannot list the directory (" + ec.message() + ")");
  std::vector<std::string> out;
  for (const auto& kv : found) out.push_back(kv.first);
  return out;
}

}  // namespace

std::string opencv_class_file(const std::string& class_id) {
  if (class_id.empty() || class_id.find_first_of(std::string("/\\\0", 3)) != std::string::npos)
    throw std::invalid_argument("class_id: '" + class_id +
                                "' cannot be part of a file name (empty, or a '/', '\\' or NUL in it)");
  return kClassPrefix + class_id + ".yml";
}

void save_opencv(const Detector& det, const std::string& directory) {
  const Settings& s = det.settings();
  if (!s.opencv_parity)
    throw std::invalid_argument(
        "detector: only a parity-mode detector (opencv_parity=True) can be saved for OpenCV; the default mode's "
        "features, score table and thresholds have no cv::linemod equivalent, so OpenCV would match differently");
  for (Modality m : s.modalities) {
    if (m == Modality::ColorNames)
      throw std::invalid_argument("modalities: color_names has no cv::linemod counterpart; cannot save for OpenCV");
    if (m == Modality::DepthNormal)
      throw std::invalid_argument(std::string("modalities: depth_normal cannot be saved for OpenCV: ") +
                                  kNotRepresentable);
  }
  // Compose everything (and check every class id) before the first file is touched.
  std::vector<std::pair<std::string, std::string>> files;  // name, text
  for (const std::string& c : det.class_ids()) files.emplace_back(opencv_class_file(c), class_yaml(det, c));
  files.emplace_back(kOpenCVDetectorFile, detector_yaml(det));
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec || !fs::is_directory(directory))
    throw std::invalid_argument("directory: cannot create '" + directory + "' (" +
                                (ec ? ec.message() : std::string("not a directory")) + ")");
  for (const auto& [name, text] : files) write_file((fs::path(directory) / name).string(), text);
}

Detector load_opencv(const std::string& directory) {
  const fs::path dir(directory);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw std::invalid_argument("directory: '" + directory + "' is not a directory" +
                                (fs::exists(dir, ec) ? "" : " (it does not exist)"));
  const Reader detector_reader((dir / kOpenCVDetectorFile).string());
  DetectorFile d;
  try {
    d = read_detector(detector_reader);
  } catch (const cv::Exception& e) {
    detector_reader.fail("", e.err);
  }
  const std::vector<std::string> classes = d.class_ids ? *d.class_ids : discover_classes(dir);
  std::vector<LoadedSet> sets;
  std::set<std::string> seen;
  for (const std::string& c : classes) {
    if (!seen.insert(c).second) detector_reader.fail("posemotion.class_ids", "class '" + c + "' listed twice");
    const Reader r(class_path(dir, c));
    try {
      std::vector<LoadedSet> more = read_class(r, d.settings, c);
      sets.insert(sets.end(), std::make_move_iterator(more.begin()), std::make_move_iterator(more.end()));
    } catch (const cv::Exception& e) {
      r.fail("", e.err);
    }
  }
  // posemotion's global template ids when every set has one and they number the sets exactly;
  // otherwise (files written by OpenCV) classes in order, each with its templates in file order.
  std::vector<int> order(sets.size());
  for (size_t i = 0; i < sets.size(); ++i) order[i] = static_cast<int>(i);
  std::vector<int> by_id(sets.size(), -1);
  bool numbered = true;
  for (size_t i = 0; i < sets.size() && numbered; ++i) {
    const std::optional<int>& g = sets[i].global_id;
    numbered = g && *g < static_cast<int>(sets.size()) && by_id[*g] < 0;
    if (numbered) by_id[*g] = static_cast<int>(i);
  }
  if (numbered) order = by_id;
  Detector det(d.settings);
  for (int i : order) det.add_loaded_set(std::move(sets[i].set));
  return det;
}

}  // namespace posemotion::linemod
