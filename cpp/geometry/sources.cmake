# Sources of the geometry component, relative to this folder.
set(COMPONENT_SOURCES
  rigid.cpp
)
