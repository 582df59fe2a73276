// Bindings of the geometry component (cpp/geometry).
#include <pybind11/eigen.h>

#include "bindings.hpp"
#include "geometry/rigid.hpp"

namespace py = pybind11;

namespace posemotion::bindings {
void bind_geometry(py::module_& m) {
  using namespace posemotion::geometry;
  m.attr("ORTHONORMAL_TOLERANCE") = kOrthonormalTolerance;
  m.def("skew", &skew, py::arg("w"), "3x3 skew-symmetric matrix with skew(w) @ x == cross(w, x).");
  m.def("vee", &vee, py::arg("S"), "Inverse of skew on the skew-symmetric part of S.");
  m.def("validate_pose", &validate_rigid, py::arg("H"), py::arg("name") = "H",
        "Check a 4x4 rigid transform; project a nearly orthonormal rotation onto SO(3). "
        "Raises ValueError naming the problem.");
  m.def("rigid_inverse", &rigid_inverse, py::arg("H"), "Inverse of a rigid transform.");
}
}  // namespace posemotion::bindings
