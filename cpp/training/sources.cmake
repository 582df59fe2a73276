# Sources of the training component (template sets from rendered views), relative to this
# folder, and the components it uses.
set(COMPONENT_SOURCES
  train_views.cpp
)
set(COMPONENT_DEPS geometry render linemod)
