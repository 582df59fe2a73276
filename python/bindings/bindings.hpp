#pragma once
// Entry points of the binding layer, one per area of the C++ core.
#include <pybind11/pybind11.h>

namespace posemotion::bindings {
void bind_geometry(pybind11::module_& m);
void bind_motion(pybind11::module_& m);
void bind_linemod(pybind11::module_& m);
void bind_render(pybind11::module_& m);
void bind_icp(pybind11::module_& m);
void bind_pose(pybind11::module_& m);
void bind_io(pybind11::module_& m);
void bind_image_io(pybind11::module_& m);
void bind_training(pybind11::module_& m);
}  // namespace posemotion::bindings
