#include <stdexcept>
#include <string>

#include "linemod/types.hpp"

#include <sstream>

#include "geometry/rigid.hpp"

namespace posemotion::linemod {

const char* modality_name(Modality m) {
  switch (m) {
    case Modality::ColorGradient: return "color_gradient";
    case Modality::DepthNormal: return "depth_normal";
    case Modality::ColorNames: return "color_names";
  }
  return "?";
}

Modality modality_from_name(const std::string& name, const std::string& arg) {
  if (name == "color_gradient") return Modality::ColorGradient;
  if (name == "depth_normal") return Modality::DepthNormal;
  if (name == "color_names") return Modality::ColorNames;
  throw std::invalid_argument(arg + ": unknown modality '" + name +
                              "' (expected color_gradient, depth_normal or color_names)");
}

int modality_num_labels(Modality m) {
  switch (m) {
    case Modality::ColorGradient: return 8;
    case Modality::DepthNormal: return 9;
    case Modality::ColorNames: return 11;
  }
  return 0;
}

void Settings::validate() const {
  if (modalities.empty()) throw std::invalid_argument("modalities: at least one modality is required");
  for (size_t i = 0; i < modalities.size(); ++i) {
    if (static_cast<int>(modalities[i]) > 2) throw std::invalid_argument("modalities: unknown modality code");
    for (size_t j = 0; j < i; ++j)
      if (modalities[i] == modalities[j])
        throw std::invalid_argument(std::string("modalities: '") + modality_name(modalities[i]) + "' given twice");
  }
  if (T.empty() || T.size() > 4)
    throw std::invalid_argument("T: expected 1 to 4 pyramid levels, got " + std::to_string(T.size()));
  for (int t : T)
    if (t <= 0 || t > 16) throw std::invalid_argument("T: spreading sizes must be in 1..16, got " + std::to_string(t));
  if (num_features < 1 || num_features > 8191)
    throw std::invalid_argument("num_features: expected 1..8191, got " + std::to_string(num_features));
  if (static_cast<long>(num_features) * static_cast<long>(modalities.size()) * 8 > 65535)
    throw std::invalid_argument("num_features: at most 8191 features per template set in all (16-bit scores)");
  if (min_features < 0 || min_features > num_features)
    throw std::invalid_argument("min_features: expected 0..num_features, got " + std::to_string(min_features));
  if (!(weak_threshold >= 0.0f) || !(strong_threshold >= weak_threshold) || !(strong_threshold < 1e5f))
    throw std::invalid_argument("strong_threshold: expected 0 <= weak_threshold <= strong_threshold");
  if (max_depth_mm <= 0 || depth_jump_mm <= 0)
    throw std::invalid_argument("max_depth_mm: depth limits must be positive");
  if (num_threads < 1 || num_threads > 256)
    throw std::invalid_argument("num_threads: expected 1..256, got " + std::to_string(num_threads));
  if (!(nms_iou >= 0.0f && nms_iou <= 1.0f)) throw std::invalid_argument("nms_iou: expected 0..1");
  if (opencv_parity) {
    // OpenCV accumulates 8 bits per feature score of at most 4.
    if (num_features > 63) throw std::invalid_argument("num_features: parity mode allows at most 63 (OpenCV's cap)");
  }
}

namespace {
// Length of the UTF-8 sequence starting at s[i] (0 if it is not a valid, shortest-form one).
size_t utf8_sequence_length(const std::string& s, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k)
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
  if (n == 2 && c < 0xC2) return 0;                          // overlong
  if (n == 3 && c == 0xE0 && byte(i + 1) < 0xA0) return 0;   // overlong
  if (n == 3 && c == 0xED && byte(i + 1) >= 0xA0) return 0;  // UTF-16 surrogate
  if (n == 4 && (c > 0xF4 || (c == 0xF0 && byte(i + 1) < 0x90) || (c == 0xF4 && byte(i + 1) >= 0x90))) return 0;
  return n;
}
}  // namespace

std::string class_id_problem(const std::string& class_id) {
  if (class_id.empty()) return "must not be empty";
  if (class_id.size() > kMaxClassIdBytes)
    return "is " + std::to_string(class_id.size()) + " bytes long, at most " + std::to_string(kMaxClassIdBytes) +
           " are stored";
  for (size_t i = 0; i < class_id.size();) {
    if (class_id[i] == '\0') return "holds a NUL byte";
    const size_t n = utf8_sequence_length(class_id, i);
    if (n == 0) return "is not valid UTF-8 (at byte " + std::to_string(i) + ")";
    i += n;
  }
  return "";
}

Eigen::Matrix4d validate_template_pose(const Eigen::Matrix4d& T_cam_obj) {
  const Eigen::Matrix4d T = geometry::validate_rigid(T_cam_obj, "T_cam_obj");
  if (!(T(2, 3) > 0.0)) {
    std::ostringstream msg;
    msg << "T_cam_obj: the object origin must lie in front of the camera (z > 0), got z = " << T(2, 3) << " m";
    throw std::invalid_argument(msg.str());
  }
  return T;
}

}  // namespace posemotion::linemod
