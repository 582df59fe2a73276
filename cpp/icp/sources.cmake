# Sources of the icp component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  point_types.cpp
  kdtree.cpp
  point_ops.cpp
  covariance.cpp
  icp.cpp
  nearest.cpp
)
# io: the point-set readers (PCD, PLY) come with the component for its users and tests.
set(COMPONENT_DEPS geometry io)
