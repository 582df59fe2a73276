#pragma once
// 6-DoF pose T_cam_obj of a detected object from a LINEMOD match (report section 3.4).
//
// Orientation (eq. 3.6-3.9): the matched template set was learnt with the object at
// T_cam_obj_template. The scene shows the object rotated about the viewing ray by the
// residual in-plane roll theta_p, so R = R_ray * R(theta_p about the template's origin ray)
// * R_template, where R_ray turns the template's origin ray onto the scene's origin ray
// (an object seen away from where it was learnt keeps its orientation *relative to the
// ray*, not to the optical axis; the report's 3.7 is the special case ray = optical axis).
//
// Position (eq. 3.26): the object's origin lies on the scene ray through its projected
// pixel; its depth is the mean over features of (scene depth at the feature) minus
// (the feature's depth below the origin at training). Without depth, LINEMOD matches at a
// single scale, so the object is as far (in focal-length units) as when it was learnt.
#include <Eigen/Core>
#include <vector>

namespace posemotion::pose {

struct TemplateView {
  Eigen::Matrix4d T_cam_obj = Eigen::Matrix4d::Identity();  // training pose, metres
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();          // training intrinsics
  Eigen::Vector2d box_origin_px = Eigen::Vector2d::Zero();  // template box top-left in the training image
};

struct OriginDepth {
  double z = 0.0;                // depth (camera z) of the object origin, metres
  double inlier_fraction = 0.0;  // features whose depth agrees within the tolerance / features given
  int inliers = 0;
  int valid = 0;  // features with a valid scene depth
};

// Eq. 3.26 made robust: offsets z_scene_i - (z_feature_template_i - z_origin_template) are
// computed for every feature with valid (> 0, finite) scene depth; their median selects the
// inliers within `tolerance_mm`, whose mean is the origin depth. All depths in millimetres.
// Throws std::invalid_argument on size mismatch or when no feature has a valid depth.
OriginDepth depth_from_features(const std::vector<double>& scene_depth_mm,
                                const std::vector<double>& template_feature_depth_mm, double template_origin_depth_mm,
                                double tolerance_mm = 15.0);

// Pose of the object in the scene camera. (x, y): top-left of the matched template box in
// the scene (pixels); roll: residual in-plane roll theta_p (radians, as estimate_inplane_roll);
// pivot_px: the point of the template box (box coordinates) that the roll turns about,
// normally the centroid of the template's features; z_origin: depth of the object origin
// from depth_from_features (metres), or NaN to use the template's distance scaled by the
// focal-length ratio. Throws std::invalid_argument on invalid K or a non-rigid pose.
Eigen::Matrix4d pose_from_match(const TemplateView& view, double x, double y, const Eigen::Matrix3d& K_scene,
                                double roll, const Eigen::Vector2d& pivot_px, double z_origin);

// Pixel (u, v) of the object origin implied by the match (see pose_from_match).
Eigen::Vector2d origin_pixel_from_match(const TemplateView& view, double x, double y, double roll,
                                        const Eigen::Vector2d& pivot_px);

// Minimal rotation turning direction a onto direction b (both non-zero).
Eigen::Matrix3d rotation_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace posemotion::pose
