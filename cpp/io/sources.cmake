# Sources of the io component, relative to this folder.
set(COMPONENT_SOURCES
)
