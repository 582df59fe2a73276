// Bindings of the geometry component (cpp/geometry).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

#include <sstream>
#include <stdexcept>

#include "bindings.hpp"
#include "geometry/rigid.hpp"
#include "geometry/se3.hpp"

namespace py = pybind11;

namespace posemotion::bindings {
namespace {
// Fixed-size float64 input with a ValueError (not pybind11's TypeError) on a wrong shape.
template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> fixed_array(const py::handle& obj, const char* name) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw std::invalid_argument(std::string(name) + ": expected a numeric array");
  const bool vec = Cols == 1;
  bool ok = vec ? (a.ndim() == 1 && a.shape(0) == Rows)
                : (a.ndim() == 2 && a.shape(0) == Rows && a.shape(1) == Cols);
  if (!ok) {
    std::ostringstream msg;
    msg << name << ": expected shape (" << Rows;
    if (!vec) msg << ", " << Cols;
    msg << (vec ? ",)" : ")") << ", got (";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) msg << (i ? ", " : "") << a.shape(i);
    msg << (a.ndim() == 1 ? ",)" : ")");
    throw std::invalid_argument(msg.str());
  }
  Eigen::Matrix<double, Rows, Cols> M;
  const double* p = a.data();
  for (int r = 0; r < Rows; ++r)
    for (int c = 0; c < Cols; ++c) M(r, c) = p[r * Cols + c];
  return M;
}
}  // namespace

void bind_geometry(py::module_& m) {
  using namespace posemotion::geometry;
  m.attr("ORTHONORMAL_TOLERANCE") = kOrthonormalTolerance;
  m.def("skew", &skew, py::arg("w"), "3x3 skew-symmetric matrix with skew(w) @ x == cross(w, x).");
  m.def("vee", &vee, py::arg("S"), "Inverse of skew on the skew-symmetric part of S.");
  m.def("validate_pose", &validate_rigid, py::arg("H"), py::arg("name") = "H",
        "Check a 4x4 rigid transform; project a nearly orthonormal rotation onto SO(3). "
        "Raises ValueError naming the problem.");
  m.def("project_to_so3", &project_to_so3, py::arg("M"),
        "Nearest rotation matrix to a 3x3 matrix (Frobenius norm, det +1).");
  m.def("rigid_inverse", &rigid_inverse, py::arg("H"), "Inverse of a rigid transform.");
  m.def(
      "rodrigues",
      [](const py::object& axis, double angle) {
        const Eigen::Vector3d n = fixed_array<3, 1>(axis, "axis");
        const double len = n.norm();
        if (!(std::abs(len - 1.0) < 1e-9)) throw std::invalid_argument("axis: expected a unit vector");
        return rodrigues(n / len, angle);
      },
      py::arg("axis"), py::arg("angle"), "Rotation matrix of angle (rad) about a unit axis.");
  m.def(
      "so3_log",
      [](const py::object& R) {
        Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
        H.topLeftCorner<3, 3>() = fixed_array<3, 3>(R, "R");
        return so3_log(validate_rigid(H, "R").topLeftCorner<3, 3>());
      },
      py::arg("R"), "Rotation vector theta * axis of R (theta in [0, pi]; see axis_angle).");
  m.def(
      "axis_angle",
      [](const py::object& R) {
        Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
        H.topLeftCorner<3, 3>() = fixed_array<3, 3>(R, "R");
        const AxisAngle aa = so3_axis_angle(validate_rigid(H, "R").topLeftCorner<3, 3>());
        return py::make_tuple(aa.axis, aa.angle);
      },
      py::arg("R"),
      "(unit axis, angle in [0, pi]) of a rotation. Exactly at pi the axis sign is chosen so "
      "that its largest component (by the diagonal of R) is positive; at 0 the axis is x.");
  m.def(
      "se3_exp",
      [](const py::object& xi) { return se3_exp(fixed_array<6, 1>(xi, "xi")); }, py::arg("xi"),
      "exp of a twist xi = [w; v] (angular first) -> 4x4 rigid transform.");
  m.def(
      "se3_log",
      [](const py::object& H) { return se3_log(validate_rigid(fixed_array<4, 4>(H, "H"), "H")); },
      py::arg("H"),
      "log of a rigid transform -> twist [w; v], |w| in [0, pi]. H is validated (a nearly "
      "orthonormal rotation is projected onto SO(3)).");
}
}  // namespace posemotion::bindings
