# Sources of the icp component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  point_types.cpp
  kdtree.cpp
  point_ops.cpp
  covariance.cpp
  icp.cpp
  nearest.cpp
  plane_fit.cpp
)
# io: the point-set readers (PCD, PLY) come with the component for its users and tests.
set(COMPONENT_DEPS geometry io)
# PCL (when POSEMOTION_WITH_PCL): RANSAC of fit_plane (plane_fit.cpp).
set(COMPONENT_USES_PCL ON)
set(COMPONENT_PCL_COMPONENTS common sample_consensus)
