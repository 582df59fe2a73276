# Sources of the icp component, relative to this folder.
set(COMPONENT_SOURCES
)
