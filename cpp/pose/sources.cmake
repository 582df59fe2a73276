# Sources of the pose component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  inplane_roll.cpp
  nms3d.cpp
  pose_from_match.cpp
)
set(COMPONENT_DEPS geometry)
