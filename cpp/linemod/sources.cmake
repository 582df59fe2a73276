# Sources of the linemod component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  types.cpp
  quantize_gradient.cpp
  quantize_normals.cpp
  quantize_color_names.cpp
  response.cpp
  window_scores.cpp
  layout.cpp
  nms.cpp
  train.cpp
  search.cpp
  detector.cpp
  serialize.cpp
  opencv_yaml.cpp
)
set(COMPONENT_DEPS geometry io)
