#pragma once
// Data types of the LINEMOD detector (Hinterstoisser et al., TPAMI 2012; report section 3.3).
//
// Conventions (see also detector.hpp):
//  - colour images are HxW CV_8UC3 in **RGB** order, depth HxW CV_16U millimetres (0 = no
//    measurement), masks HxW CV_8U (non-zero = object).
//  - A quantized image stores one bit per label (bit b set = label b), so a pixel of a spread
//    image can hold several labels. Labels per modality: gradients 8, normals 9, colour names 11.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace posemotion::linemod {

enum class Modality : std::uint8_t { ColorGradient = 0, DepthNormal = 1, ColorNames = 2 };

// "color_gradient", "depth_normal", "color_names".
const char* modality_name(Modality m);
// Inverse of modality_name(); throws std::invalid_argument naming `arg` for unknown names.
Modality modality_from_name(const std::string& name, const std::string& arg = "modalities");
// Number of labels of a modality (8, 9, 11).
int modality_num_labels(Modality m);

struct Settings {
  std::vector<Modality> modalities{Modality::ColorGradient};
  // Spreading size per pyramid level, finest first (OpenCV's default {5, 8}).
  std::vector<int> T{5, 8};
  // Features per modality at level 0; level l uses num_features >> l (as OpenCV does).
  int num_features = 63;
  // Fewest features a template may have at level 0 (0 = num_features: no shortfall allowed).
  int min_features = 0;
  // Gradient thresholds on the magnitude of the Sobel gradient of the strongest channel.
  float weak_threshold = 10.0f;
  float strong_threshold = 55.0f;
  // Depth normals: ignore depth beyond this distance and across jumps larger than this.
  int max_depth_mm = 2000;
  int depth_jump_mm = 50;
  // Configure everything like OpenCV's cv::linemod (LUT 4..0, contour-ring features, its
  // coarse-level threshold remapping and 16x16 local search) so results can be compared.
  bool opencv_parity = false;
  // Threads for preprocessing and matching (1 = single-threaded).
  int num_threads = 1;
  // Non-maximum suppression: matches of one class overlapping a better one by more than this
  // intersection-over-union are dropped.
  float nms_iou = 0.5f;

  // Throws std::invalid_argument naming the offending setting.
  void validate() const;
};

// One template feature. Coordinates are relative to the template's top-left corner at the
// template's pyramid level.
struct Feature {
  int x = 0, y = 0;
  int label = 0;       // 0 .. modality_num_labels-1
  float angle = 0.0f;  // unquantized gradient direction atan2(gy, gx) in radians
                       // (normals: azimuth of the normal; colour names: 0)
  int depth_mm = 0;    // depth at the feature when depth was given, else 0
};

// Features of one modality at one pyramid level.
struct Template {
  Modality modality = Modality::ColorGradient;
  int level = 0;
  int width = 0, height = 0;  // extent of the template set's features at this level
  std::vector<Feature> features;
};

// Everything trained from one view: one Template per (level, modality), index
// level * num_modalities + modality_index, plus what pose estimation needs later.
struct TemplateSet {
  std::string class_id;
  std::vector<Template> templates;
  // Top-left corner and size of the template in the training image (level-0 pixels): a match
  // at (x, y) means this corner was found at (x, y) of the query image.
  int offset_x = 0, offset_y = 0, width = 0, height = 0;
  bool has_pose = false;
  Eigen::Matrix4d T_cam_obj = Eigen::Matrix4d::Identity();  // metres
  bool has_K = false;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
};

// Longest class id a detector file stores (bytes of UTF-8).
constexpr size_t kMaxClassIdBytes = 4096;

// Why `class_id` cannot name a template set ("" when it can): it must be non-empty, at most
// kMaxClassIdBytes long, free of NUL bytes and valid UTF-8 (it is a Python str on the other
// side), so that every id add_template accepts is one that save and load round-trip.
std::string class_id_problem(const std::string& class_id);

// Throws std::invalid_argument("T_cam_obj: ...") unless the template's pose is rigid and its
// origin lies in front of the camera (z > 0): the pose of a view the camera saw.
Eigen::Matrix4d validate_template_pose(const Eigen::Matrix4d& T_cam_obj);

struct Match {
  int x = 0, y = 0;  // top-left of the template box in the query image (level 0)
  int width = 0, height = 0;
  float similarity = 0.0f;  // percent of the template set's maximum raw score
  int raw = 0;              // raw sum of the per-feature lookup-table scores
  std::string class_id;
  int template_id = -1;
};

struct LearnResult {
  bool added = false;
  int template_id = -1;
  float best_similarity = 0.0f;
  std::string reason;
};

}  // namespace posemotion::linemod
