# Sources of the io component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  image_io.cpp
  image_check.cpp
  point_cloud.cpp
  point_cloud_pcd.cpp
  pcd_header.cpp
  mesh.cpp
  mesh_simplify.cpp
  ply.cpp
  obj.cpp
  file_bytes.cpp
)
set(COMPONENT_DEPS geometry)
# The PCD reader is our own (point_cloud_pcd.cpp says why), so io does not use PCL.
