# Sources of the io component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  mesh.cpp
  ply.cpp
  obj.cpp
  file_bytes.cpp
)
set(COMPONENT_DEPS geometry)
