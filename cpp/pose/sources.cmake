# Sources of the pose component, relative to this folder.
set(COMPONENT_SOURCES
)
