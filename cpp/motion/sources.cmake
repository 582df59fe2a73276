# Sources of the motion component, relative to this folder.
set(COMPONENT_SOURCES
)
