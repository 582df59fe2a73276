# Sources of the linemod component, relative to this folder.
set(COMPONENT_SOURCES
)
