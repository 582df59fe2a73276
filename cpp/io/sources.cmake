# Sources of the io component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  image_io.cpp
  image_check.cpp
  point_cloud.cpp
  point_cloud_pcd.cpp
  pcd_header.cpp
  mesh.cpp
  ply.cpp
  obj.cpp
  file_bytes.cpp
)
set(COMPONENT_DEPS geometry)
# PCL (when POSEMOTION_WITH_PCL): the PCD reader (point_cloud_pcd.cpp).
set(COMPONENT_USES_PCL ON)
set(COMPONENT_PCL_COMPONENTS common io)
