# Sources of the pose component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  align_corner.cpp
  color_check.cpp
  color_samples.cpp
  depth_refine.cpp
  feature_depth.cpp
  gradient_angles.cpp
  inplane_roll.cpp
  nms3d.cpp
  pose_from_match.cpp
  verify.cpp
)
set(COMPONENT_DEPS geometry render icp)
