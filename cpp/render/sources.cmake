# Sources of the render component, relative to this folder.
set(COMPONENT_SOURCES
)
