# Sources of the geometry component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  camera.cpp
  morphology.cpp
  rigid.cpp
  se3.cpp
)
set(COMPONENT_DEPS)
