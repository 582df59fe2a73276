#pragma once
// Templates in the YAML files of OpenCV's cv::linemod (opencv_contrib rgbd), written and read
// with cv::FileStorage, so that a parity-mode detector's templates can be matched by OpenCV and
// templates trained by OpenCV can be matched here with the same results.
//
// A saved detector is a directory:
//   detector.yml           what cv::linemod::Detector::write writes and Detector::read reads:
//                          pyramid_levels, T (one spreading size per level) and modalities (a
//                          list of maps; ColorGradient: type, weak_threshold, num_features,
//                          strong_threshold).
//   templates_<class>.yml  one file per class, what Detector::writeClass writes and readClasses
//                          reads: class_id, modalities (names), pyramid_levels, template_pyramids
//                          (template_id = index within the class, templates: one map per
//                          pyramid level with width, height, pyramid_level and features, each a
//                          flow list [x, y, label]).
// OpenCV loads it with Detector::read(FileStorage("<dir>/detector.yml").root()) and
// readClasses(ids, "<dir>/templates_%s.yml") (the directory must not contain '%').
//
// What OpenCV's format lacks is stored under keys named `posemotion`, which OpenCV never reads:
// in detector.yml the class order and the settings OpenCV does not have (min_features, nms_iou,
// num_threads); in each template pyramid the global template id, the training view's offset,
// T_cam_obj, K, and every feature's angle and depth. A directory written by OpenCV has none of
// them: its template sets load with offset (0, 0), no pose, no K, angle 0 and depth 0, classes
// in OpenCV's order (sorted by class id) with their templates in file order.
//
// Only parity mode (Settings::opencv_parity) with the color_gradient modality is representable:
// the default mode's features, score table and thresholds have no cv::linemod counterpart,
// color_names has no OpenCV modality, and posemotion's depth_normal quantizes normals
// differently from OpenCV's DepthNormal (intrinsics instead of a fixed focal length, 9 labels
// instead of 8), so its templates would not mean the same to OpenCV. Both directions refuse
// these with std::invalid_argument saying why, as they refuse a malformed file (naming it).
#include <string>

#include "linemod/detector.hpp"

namespace posemotion::linemod {

inline constexpr const char* kOpenCVDetectorFile = "detector.yml";

// "templates_<class_id>.yml"; throws std::invalid_argument when the class id cannot be part of
// a file name (empty, or a '/', '\\' or NUL in it).
std::string opencv_class_file(const std::string& class_id);

// Writes detector.yml and one templates_<class>.yml per class into `directory` (created when
// missing; files of the same names are replaced, others are left alone).
void save_opencv(const Detector& detector, const std::string& directory);

// Reads a directory written by save_opencv or by cv::linemod (detector.yml plus the class
// files: the classes listed in detector.yml when it lists them, else every templates_*.yml or
// templates_*.yml.gz in the directory) into a parity-mode detector.
Detector load_opencv(const std::string& directory);

}  // namespace posemotion::linemod
