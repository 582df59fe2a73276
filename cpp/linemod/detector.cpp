// The Detector: template sets, frame validation, matching (the search itself is in search.cpp:
// preprocessing into linear memories per pyramid level, then per template set a full search at
// the coarsest level and local refinement at the finer levels; TPAMI 2012, sec. 2.5; report
// 3.3.5), NMS of the hits, similarity at one place and online learning.
#include "linemod/detector.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "geometry/camera.hpp"
#include "geometry/rigid.hpp"
#include "linemod/nms.hpp"
#include "linemod/parallel.hpp"
#include "linemod/quantize.hpp"
#include "linemod/search.hpp"

namespace posemotion::linemod {
namespace {

std::string shape_of(const cv::Mat& m) {
  return std::to_string(m.rows) + "x" + std::to_string(m.cols) + "x" + std::to_string(m.channels()) + " (OpenCV type " +
         std::to_string(m.type()) + ")";
}

bool uses(const Settings& s, Modality m) {
  return std::find(s.modalities.begin(), s.modalities.end(), m) != s.modalities.end();
}

}  // namespace

void validate_frame(const Frame& f, const Settings& s, const cv::Mat* mask) {
  if (f.rgb.empty() || f.rgb.type() != CV_8UC3)
    throw std::invalid_argument("color: expected an HxWx3 uint8 RGB image, got " + shape_of(f.rgb));
  const int min_size = 8 << (s.T.size() - 1);
  if (f.rgb.cols < min_size || f.rgb.rows < min_size)
    throw std::invalid_argument("color: image of " + std::to_string(f.rgb.cols) + "x" + std::to_string(f.rgb.rows) +
                                " is too small (at least " + std::to_string(min_size) + " pixels per side)");
  if (!f.depth.empty()) {
    if (f.depth.type() != CV_16UC1)
      throw std::invalid_argument("depth: expected an HxW uint16 image in millimetres, got " + shape_of(f.depth));
    if (f.depth.size() != f.rgb.size())
      throw std::invalid_argument("depth: size " + std::to_string(f.depth.cols) + "x" + std::to_string(f.depth.rows) +
                                  " differs from color's " + std::to_string(f.rgb.cols) + "x" +
                                  std::to_string(f.rgb.rows));
  }
  if (uses(s, Modality::DepthNormal)) {
    if (f.depth.empty()) throw std::invalid_argument("depth: required by the depth_normal modality");
    if (!f.K) throw std::invalid_argument("K: required by the depth_normal modality");
  }
  if (f.K) geometry::validate_intrinsics(*f.K, "K");
  if (mask) {
    if (mask->empty() || mask->type() != CV_8UC1)
      throw std::invalid_argument("mask: expected an HxW uint8 or bool image, got " + shape_of(*mask));
    if (mask->size() != f.rgb.size())
      throw std::invalid_argument("mask: size " + std::to_string(mask->cols) + "x" + std::to_string(mask->rows) +
                                  " differs from color's " + std::to_string(f.rgb.cols) + "x" +
                                  std::to_string(f.rgb.rows));
  }
}

Detector::Detector(Settings settings) : settings_(std::move(settings)) { settings_.validate(); }

void Detector::set_num_threads(int n) {
  Settings s = settings_;
  s.num_threads = n;
  s.validate();
  settings_ = s;
}

int Detector::add_template(const std::string& class_id, const Frame& frame, const cv::Mat& mask,
                           const std::optional<Eigen::Matrix4d>& T_cam_obj) {
  if (const std::string why = class_id_problem(class_id); !why.empty()) throw std::invalid_argument("class_id: " + why);
  validate_frame(frame, settings_, &mask);
  std::optional<Eigen::Matrix4d> pose;
  if (T_cam_obj) pose = validate_template_pose(*T_cam_obj);
  TemplateSet set = train_template_set(settings_, class_id, frame, mask);
  if (pose) {
    set.has_pose = true;
    set.T_cam_obj = *pose;
  }
  add_loaded_set(std::move(set));
  return static_cast<int>(sets_.size()) - 1;
}

void Detector::add_loaded_set(TemplateSet set) {
  // Both or neither: layouts_.add changes nothing when it throws, and the set is appended
  // first (an append that throws has no effect either).
  sets_.push_back(std::move(set));
  try {
    layouts_.add(settings_, sets_.back());
  } catch (...) {
    sets_.pop_back();
    throw;
  }
}

void Detector::merge(const Detector& other) {
  const Settings &a = settings_, &b = other.settings_;
  const char* differs = nullptr;
  if (a.modalities != b.modalities) differs = "modalities";
  else if (a.T != b.T) differs = "T";
  else if (a.num_features != b.num_features) differs = "num_features";
  else if (a.min_features != b.min_features) differs = "min_features";
  else if (a.weak_threshold != b.weak_threshold) differs = "weak_threshold";
  else if (a.strong_threshold != b.strong_threshold) differs = "strong_threshold";
  else if (a.max_depth_mm != b.max_depth_mm) differs = "max_depth_mm";
  else if (a.depth_jump_mm != b.depth_jump_mm) differs = "depth_jump_mm";
  else if (a.opencv_parity != b.opencv_parity) differs = "opencv_parity";
  else if (a.nms_iou != b.nms_iou) differs = "nms_iou";
  if (differs) throw std::invalid_argument(std::string("other: its ") + differs + " differ from this detector's");
  // Built aside and swapped in: all or nothing, and `other` may be *this.
  std::vector<TemplateSet> sets = sets_;
  FeatureLayouts layouts = layouts_;
  for (const TemplateSet& set : other.sets_) {
    sets.push_back(set);
    layouts.add(settings_, sets.back());
  }
  sets_.swap(sets);
  layouts_ = std::move(layouts);
}

std::vector<Match> Detector::match(const Frame& frame, float threshold, const std::vector<std::string>& class_ids,
                                   bool nms) const {
  validate_frame(frame, settings_, nullptr);
  if (!(threshold >= 0.0f && threshold <= 100.0f))
    throw std::invalid_argument("threshold: expected a percentage in 0..100");
  for (const std::string& id : class_ids)
    if (num_templates(id) == 0) throw std::invalid_argument("class_ids: the detector has no class '" + id + "'");
  search::Prepared& p = search::thread_prepared();
  search::prepare(p, frame, settings_, static_cast<int>(settings_.T.size()));
  std::vector<int> ids;
  for (int i = 0; i < num_templates(); ++i)
    if (class_ids.empty() || std::find(class_ids.begin(), class_ids.end(), sets_[i].class_id) != class_ids.end())
      ids.push_back(i);
  const int nt = std::max(1, settings_.num_threads);
  std::vector<std::vector<search::Hit>> per_thread(nt);
  std::vector<std::vector<uint16_t>> acc(nt);
  parallel_for_slots(static_cast<int>(ids.size()), nt, 8, [&](int slot, int k) {
    search::match_one(p, settings_, sets_[ids[k]], layouts_, ids[k], threshold, per_thread[slot], acc[slot]);
  });
  std::vector<search::Hit> all;
  for (const std::vector<search::Hit>& v : per_thread) all.insert(all.end(), v.begin(), v.end());
  std::sort(all.begin(), all.end(), search::better);
  // Refinement of neighbouring coarse candidates can land on the same place twice.
  all.erase(std::unique(all.begin(), all.end(),
                        [](const search::Hit& a, const search::Hit& b) {
                          return a.template_id == b.template_id && a.x == b.x && a.y == b.y;
                        }),
            all.end());
  const auto to_match = [&](const search::Hit& h) {
    const TemplateSet& set = sets_[h.template_id];
    Match m;
    m.x = h.x;
    m.y = h.y;
    m.width = set.width;
    m.height = set.height;
    m.similarity = h.similarity;
    m.raw = h.raw;
    m.class_id = set.class_id;
    m.template_id = h.template_id;
    return m;
  };
  std::vector<Match> out;
  if (!nms) {
    out.reserve(all.size());
    for (const search::Hit& h : all) out.push_back(to_match(h));
    return out;
  }
  // Classes as small integers (one string comparison per template set, not per pair of matches).
  std::map<std::string, int> class_index;
  std::vector<NmsBox> boxes;
  boxes.reserve(all.size());
  for (const search::Hit& h : all) {
    const TemplateSet& set = sets_[h.template_id];
    const int ci = class_index.emplace(set.class_id, static_cast<int>(class_index.size())).first->second;
    boxes.push_back({h.x, h.y, set.width, set.height, ci});
  }
  for (int i : greedy_nms(boxes, settings_.nms_iou)) out.push_back(to_match(all[i]));
  return out;
}

Match Detector::similarity(int template_id, const Frame& frame, int x, int y) const {
  const TemplateSet& set = template_set(template_id);
  validate_frame(frame, settings_, nullptr);
  search::Prepared& p = search::thread_prepared();
  search::prepare(p, frame, settings_, 1);
  const search::Score score = search::score_at(p, settings_, set, x, y);
  Match m;
  m.x = x;
  m.y = y;
  m.width = set.width;
  m.height = set.height;
  m.raw = score.raw;
  m.similarity = score.similarity;
  m.class_id = set.class_id;
  m.template_id = template_id;
  return m;
}

LearnResult Detector::learn(const std::string& class_id, const Frame& frame, const cv::Mat& mask, float t_low,
                            float t_high, const std::optional<Eigen::Matrix4d>& T_cam_obj) {
  if (!(t_low >= 0.0f && t_low <= t_high && t_high <= 100.0f))
    throw std::invalid_argument("t_low: expected 0 <= t_low <= t_high <= 100");
  if (const std::string why = class_id_problem(class_id); !why.empty()) throw std::invalid_argument("class_id: " + why);
  validate_frame(frame, settings_, &mask);
  if (T_cam_obj) validate_template_pose(*T_cam_obj);  // also when the frame adds no template
  LearnResult res;
  char buf[160];
  if (num_templates(class_id) == 0) {
    res.template_id = add_template(class_id, frame, mask, T_cam_obj);
    res.added = true;
    res.reason = "class empty: added";
    return res;
  }
  // Best similarity of the class around the mask: match in the mask's box plus half its size.
  const cv::Rect box = cv::boundingRect(mask != 0);
  if (box.area() == 0) throw std::invalid_argument("mask: empty (no non-zero pixel)");
  const int margin = std::max(box.width, box.height) / 2 + 4 * settings_.T.back();
  const cv::Rect region = cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin) &
                          cv::Rect(0, 0, frame.rgb.cols, frame.rgb.rows);
  Frame crop;
  crop.rgb = frame.rgb(region).clone();
  if (!frame.depth.empty()) crop.depth = frame.depth(region).clone();
  if (frame.K) {
    Eigen::Matrix3d K = *frame.K;
    K(0, 2) -= region.x;
    K(1, 2) -= region.y;
    crop.K = K;
  }
  const std::vector<Match> found = match(crop, 0.0f, {class_id}, false);
  res.best_similarity = found.empty() ? 0.0f : found.front().similarity;
  if (res.best_similarity < t_low) {
    std::snprintf(buf, sizeof buf, "best similarity %.1f below t_low %.1f: not added", res.best_similarity, t_low);
  } else if (res.best_similarity >= t_high) {
    std::snprintf(buf, sizeof buf, "best similarity %.1f above t_high %.1f: not added", res.best_similarity, t_high);
  } else {
    res.template_id = add_template(class_id, frame, mask, T_cam_obj);
    res.added = true;
    std::snprintf(buf, sizeof buf, "best similarity %.1f between t_low %.1f and t_high %.1f: added",
                  res.best_similarity, t_low, t_high);
  }
  res.reason = buf;
  return res;
}

std::vector<cv::Mat> Detector::quantize(const Frame& frame) const {
  validate_frame(frame, settings_, nullptr);
  std::vector<cv::Mat> out;
  for (Modality mod : settings_.modalities) {
    if (mod == Modality::ColorGradient) out.push_back(quantize_gradients(frame.rgb, settings_, false).bits);
    else if (mod == Modality::DepthNormal) {
      const Eigen::Matrix3d& K = *frame.K;
      out.push_back(quantize_normals(frame.depth, K(0, 0), K(1, 1), K(0, 2), K(1, 2), settings_, false).bits);
    } else out.push_back(quantize_color_names(frame.rgb, settings_, false).bits);
  }
  return out;
}

int Detector::num_templates(const std::string& class_id) const {
  return static_cast<int>(
      std::count_if(sets_.begin(), sets_.end(), [&](const TemplateSet& t) { return t.class_id == class_id; }));
}

std::vector<std::string> Detector::class_ids() const {
  std::vector<std::string> out;
  for (const TemplateSet& t : sets_)
    if (std::find(out.begin(), out.end(), t.class_id) == out.end()) out.push_back(t.class_id);
  return out;
}

const TemplateSet& Detector::template_set(int id) const {
  if (id < 0 || id >= num_templates())
    throw std::invalid_argument("template_id: " + std::to_string(id) + " out of range (0.." +
                                std::to_string(num_templates() - 1) + ")");
  return sets_[id];
}

}  // namespace posemotion::linemod
