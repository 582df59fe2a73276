# Sources of the io component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  image_io.cpp
)
set(COMPONENT_DEPS geometry)
