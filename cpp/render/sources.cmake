# Sources of the render component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  camera.cpp
  raster.cpp
  renderer.cpp
  views.cpp
)
set(COMPONENT_DEPS geometry io)
