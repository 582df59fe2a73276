#pragma once
// LINEMOD detector (Hinterstoisser et al., TPAMI 2012; report section 3.3): templates of colour
// gradients, surface normals and colour names matched through spread, linearised response maps
// on a coarse-to-fine pyramid.
//
// Images: colour HxW CV_8UC3 **RGB**, depth HxW CV_16U millimetres (0 = none), mask HxW CV_8U.
// Any image size is accepted: response maps are zero-padded internally to whole T x T cells and
// a template is only scored where all its features lie inside the image (no wrap-around).
//
// Score (one definition at every pyramid level): raw = sum over the template set's features of
// the lookup-table score (response.hpp) of the feature's label against the spread image at the
// feature's position; similarity = 100 * raw / (sum of the features' maximum scores), percent.
// A threshold keeps a match when similarity >= threshold, at every level. (Parity mode instead
// reproduces OpenCV: its coarse-level threshold remapping to 50..100 %, its coarse positions
// that wrap around the right border into the next cell row, and its 16x16 local search.)
//
// Match position: the top-left of the template box at the centre of the T x T spreading cell,
// x = cx * T + (T - 1) / 2 (OpenCV's convention), so similarity(id, ..., m.x, m.y) reproduces m.
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "linemod/layout.hpp"
#include "linemod/types.hpp"

namespace posemotion::linemod {

// One query or training image with its optional depth and intrinsics.
struct Frame {
  cv::Mat rgb;
  cv::Mat depth;                     // empty when absent
  std::optional<Eigen::Matrix3d> K;  // required with the depth_normal modality
};

class Detector {
 public:
  explicit Detector(Settings settings = {});

  const Settings& settings() const { return settings_; }
  void set_num_threads(int n);

  // Trains a template set from the masked view and returns its id (= index). Only the mask's
  // bounding box plus a margin is processed. Throws std::invalid_argument for bad inputs or
  // when the mask yields too few features (the message says how many were found).
  int add_template(const std::string& class_id, const Frame& frame, const cv::Mat& mask,
                   const std::optional<Eigen::Matrix4d>& T_cam_obj = std::nullopt);

  // All matches with similarity >= threshold (percent), best first; class_ids empty = all.
  std::vector<Match> match(const Frame& frame, float threshold, const std::vector<std::string>& class_ids = {},
                           bool nms = true) const;

  // Score of one template set with its top-left at (x, y) (same convention as Match).
  Match similarity(int template_id, const Frame& frame, int x, int y) const;

  // Online learning (report 3.4.3): adds a template set only when the class is empty or the
  // best similarity of the class around the mask lies in [t_low, t_high).
  LearnResult learn(const std::string& class_id, const Frame& frame, const cv::Mat& mask, float t_low, float t_high,
                    const std::optional<Eigen::Matrix4d>& T_cam_obj = std::nullopt);

  // Level-0 quantized images (CV_16U label bits before spreading), one per active modality.
  std::vector<cv::Mat> quantize(const Frame& frame) const;

  int num_templates() const { return static_cast<int>(sets_.size()); }
  int num_templates(const std::string& class_id) const;
  std::vector<std::string> class_ids() const;  // in order of first appearance
  const TemplateSet& template_set(int template_id) const;
  const std::vector<TemplateSet>& template_sets() const { return sets_; }

  // Persistence (serialize.cpp): versioned binary format with a CRC-32 over the payload.
  std::vector<std::uint8_t> serialize() const;
  static Detector deserialize(const std::uint8_t* data, std::size_t size, const std::string& source);
  void save(const std::string& path) const;
  static Detector load(const std::string& path);

  // Internal, exposed for the format reader and the training engine: appends a trained set.
  void add_loaded_set(TemplateSet set);

  // Appends every template set of `other`, in its order (their ids continue after this
  // detector's), so that sets trained apart (one detector per object, e.g. on other
  // processes) merge into the detector that training them one after the other would give.
  // Throws std::invalid_argument when the settings that shape templates differ (all but
  // num_threads); `other` may be this detector.
  void merge(const Detector& other);

 private:
  Settings settings_;
  std::vector<TemplateSet> sets_;
  FeatureLayouts layouts_;  // of every set, in the order of sets_
};

// Throws std::invalid_argument naming the argument when the frame does not fit the settings
// (dtype, shape, size mismatch, missing depth or K, bad K). `mask` may be null.
void validate_frame(const Frame& frame, const Settings& s, const cv::Mat* mask);

// Internal: trains one template set (train.cpp).
TemplateSet train_template_set(const Settings& s, const std::string& class_id, const Frame& frame, const cv::Mat& mask);

}  // namespace posemotion::linemod
