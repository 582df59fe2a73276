// Bindings of the geometry component (cpp/geometry), and two thin OpenCV image helpers
// (colour space, mask dilation) of the Python package.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

#include <cstring>
#include <opencv2/core.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "bindings.hpp"
#include "geometry/camera.hpp"
#include "geometry/morphology.hpp"
#include "geometry/rigid.hpp"
#include "geometry/se3.hpp"
#include "pose/color_check.hpp"

namespace py = pybind11;

namespace posemotion::bindings {
namespace {
// The rotation block of a 3x3 rotation or a 4x4 rigid pose, validated (validate_rigid).
Eigen::Matrix3d rotation_of(const py::object& obj, const std::string& name) {
  const py::array a = as_numeric_array(obj, name);
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  if (a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3) H.topLeftCorner<3, 3>() = matrix_of<3, 3>(a, name);
  else if (a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) H = matrix_of<4, 4>(a, name);
  else throw std::invalid_argument(name + ": expected a 3x3 rotation or a 4x4 pose, got " + describe(a));
  return geometry::validate_rigid(H, name).topLeftCorner<3, 3>();
}

// (N, 3, 3) rotations (or one 3x3 when allow_single), C-contiguous float64.
DoubleArray rotation_stack(const py::object& obj, const std::string& name, bool allow_single) {
  const py::array a = as_numeric_array(obj, name);
  const bool stack = a.ndim() == 3 && a.shape(1) == 3 && a.shape(2) == 3;
  const bool single = allow_single && a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3;
  if (!stack && !single)
    throw std::invalid_argument(name +
                                (allow_single ? ": expected an (N, 3, 3) array or one 3x3 rotation, got "
                                              : ": expected an (N, 3, 3) array of rotations, got ") +
                                describe(a));
  return DoubleArray::ensure(a);
}

// Index of the first matrix of p[0..n) (row-major 3x3) that is not a rotation (non-finite,
// |R^T R - I| > ORTHONORMAL_TOLERANCE or det <= 0), or -1. Cheaper than validate_rigid's
// projection, for batches.
py::ssize_t first_non_rotation(const double* p, py::ssize_t n) {
  for (py::ssize_t i = 0; i < n; ++i) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(p + 9 * i);
    if (!R.allFinite() ||
        (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > geometry::kOrthonormalTolerance ||
        !(R.determinant() > 0.0))
      return i;
  }
  return -1;
}
template <int N>
Eigen::Matrix<double, N, 1> finite_vector(const py::object& obj, const std::string& name) {
  const Eigen::Matrix<double, N, 1> v = vector_of<N>(obj, name);
  require_finite(v.data(), N, name);
  return v;
}

template <int R, int C>
Eigen::Matrix<double, R, C> finite_matrix(const py::object& obj, const std::string& name) {
  const Eigen::Matrix<double, R, C> M = matrix_of<R, C>(obj, name);
  require_finite(M.data(), R * C, name);
  return M;
}
}  // namespace

void bind_geometry(py::module_& m) {
  using namespace posemotion::geometry;
  m.attr("ORTHONORMAL_TOLERANCE") = kOrthonormalTolerance;
  // NaN and infinity would pass through this maths silently: every entry point refuses them.
  m.def(
      "skew", [](const py::object& w) { return skew(finite_vector<3>(w, "w")); }, py::arg("w"),
      "3x3 skew-symmetric matrix with skew(w) @ x == cross(w, x).");
  m.def(
      "vee", [](const py::object& S) { return vee(finite_matrix<3, 3>(S, "S")); }, py::arg("S"),
      "Inverse of skew on the skew-symmetric part of S.");
  m.def("validate_pose", &validate_rigid, py::arg("H"), py::arg("name") = "H",
        "Check a 4x4 rigid transform; project a nearly orthonormal rotation onto SO(3). "
        "Raises ValueError naming the problem.");
  m.def(
      "project_to_so3", [](const py::object& M) { return project_to_so3(finite_matrix<3, 3>(M, "M")); }, py::arg("M"),
      "Nearest rotation matrix to a 3x3 matrix (Frobenius norm, det +1).");
  m.def(
      "rigid_inverse",
      [](const py::object& H) {
        const Eigen::Matrix4d Hm = finite_matrix<4, 4>(H, "H");
        validate_rigid(Hm, "H");  // refuses a matrix that is no rigid transform
        return rigid_inverse(Hm);
      },
      py::arg("H"), "Inverse of a rigid transform (validated: finite, orthonormal rotation, last row 0 0 0 1).");
  m.def(
      "rodrigues",
      [](const py::object& axis, double angle) {
        const Eigen::Vector3d n = finite_vector<3>(axis, "axis");
        if (!std::isfinite(angle)) throw std::invalid_argument("angle: expected a finite number of radians");
        const double len = n.norm();
        if (!(std::abs(len - 1.0) < 1e-9)) throw std::invalid_argument("axis: expected a unit vector");
        return rodrigues(n / len, angle);
      },
      py::arg("axis"), py::arg("angle"), "Rotation matrix of angle (rad) about a unit axis.");
  m.def(
      "so3_log",
      [](const py::object& R) {
        Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
        H.topLeftCorner<3, 3>() = matrix_of<3, 3>(R, "R");
        return so3_log(validate_rigid(H, "R").topLeftCorner<3, 3>());
      },
      py::arg("R"), "Rotation vector theta * axis of R (theta in [0, pi]; see axis_angle).");
  m.def(
      "axis_angle",
      [](const py::object& R) {
        Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
        H.topLeftCorner<3, 3>() = matrix_of<3, 3>(R, "R");
        const AxisAngle aa = so3_axis_angle(validate_rigid(H, "R").topLeftCorner<3, 3>());
        return py::make_tuple(aa.axis, aa.angle);
      },
      py::arg("R"),
      "(unit axis, angle in [0, pi]) of a rotation. Exactly at pi the axis sign is chosen so "
      "that its largest component (by the diagonal of R) is positive; at 0 the axis is x.");
  m.def(
      "se3_exp", [](const py::object& xi) { return se3_exp(finite_vector<6>(xi, "xi")); }, py::arg("xi"),
      "exp of a twist xi = [w; v] (angular first) -> 4x4 rigid transform.");
  m.def(
      "se3_log", [](const py::object& H) { return se3_log(validate_rigid(matrix_of<4, 4>(H, "H"), "H")); },
      py::arg("H"),
      "log of a rigid transform -> twist [w; v], |w| in [0, pi]. H is validated (a nearly "
      "orthonormal rotation is projected onto SO(3)).");
  m.def(
      "validate_intrinsics",
      [](const py::object& K, const std::string& name) {
        const Eigen::Matrix3d Km = matrix_of<3, 3>(K, name);
        validate_intrinsics(Km, name);
        return Km;
      },
      py::arg("K"), py::arg("name") = "K",
      "K as a float64 3x3 pinhole matrix [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with finite entries and "
      "fx, fy > 0; ValueError naming `name` otherwise.");
  m.def(
      "project_points",
      [](const py::object& points, const py::object& T_cam_obj, const py::object& K) {
        const Points3 P = rows_of<3>(points, "points", true);
        const Eigen::Matrix4d T = validate_rigid(matrix_of<4, 4>(T_cam_obj, "T_cam_obj"), "T_cam_obj");
        const Eigen::Matrix3d Km = matrix_of<3, 3>(K, "K");
        validate_intrinsics(Km, "K");
        py::gil_scoped_release release;
        return project(P, T, Km);
      },
      py::arg("points"), py::arg("T_cam_obj"), py::arg("K"),
      "(N, 2) float64 pixels (u, v) of (N, 3) object-frame points seen from T_cam_obj through K; "
      "NaN for points at or behind the camera (camera z <= 0).");
  m.def(
      "backproject_pixels",
      [](const py::object& pixels, const py::object& z, const py::object& K) {
        const Pixels2 uv = rows_of<2>(pixels, "pixels", true);
        const py::array za = as_numeric_array(z, "z");
        if (za.ndim() != 1 || za.shape(0) != uv.rows())
          throw std::invalid_argument("z: expected an (N,) array with N = " + std::to_string(uv.rows()) +
                                      " (one depth per pixel), got " + describe(za));
        const auto zd = DoubleArray::ensure(za);
        const Eigen::VectorXd depth = Eigen::Map<const Eigen::VectorXd>(zd.data(), uv.rows());
        require_finite(depth.data(), static_cast<size_t>(depth.size()), "z");
        const Eigen::Matrix3d Km = matrix_of<3, 3>(K, "K");
        validate_intrinsics(Km, "K");
        py::gil_scoped_release release;
        return backproject(uv, depth, Km);
      },
      py::arg("pixels"), py::arg("z"), py::arg("K"),
      "(N, 3) float64 camera-frame points of (N, 2) pixels (u, v) at depths z (N,) in metres.");
  m.def(
      "rotation_angle",
      [](const py::object& R_a, const py::object& R_b) {
        return rotation_angle(rotation_of(R_a, "R_a"), rotation_of(R_b, "R_b"));
      },
      py::arg("R_a"), py::arg("R_b"),
      "Angle (rad, [0, pi]) of R_a^T R_b, by atan2 of its sine and cosine (accurate near 0 and pi). "
      "Each argument is a 3x3 rotation or a 4x4 pose (its rotation block).");
  m.def(
      "rotation_angles",
      [](const py::object& R_a, const py::object& R_b) {
        const DoubleArray a = rotation_stack(R_a, "R_a", false), b = rotation_stack(R_b, "R_b", true);
        const py::ssize_t n = a.shape(0);
        const bool one_b = b.ndim() == 2;
        if (!one_b && b.shape(0) != n)
          throw std::invalid_argument("R_b: expected " + std::to_string(n) + " rotations (as many as R_a), got " +
                                      std::to_string(b.shape(0)));
        py::array_t<double> out(n);
        double* o = out.mutable_data();
        const double *pa = a.data(), *pb = b.data();
        py::ssize_t bad_a, bad_b;
        {
          py::gil_scoped_release release;
          bad_a = first_non_rotation(pa, n);
          bad_b = first_non_rotation(pb, one_b ? 1 : n);
          if (bad_a < 0 && bad_b < 0) {
            using RowMap = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
            for (py::ssize_t i = 0; i < n; ++i)
              o[i] = rotation_angle(RowMap(pa + 9 * i), RowMap(pb + (one_b ? 0 : 9 * i)));
          }
        }
        if (bad_a >= 0) throw std::invalid_argument("R_a[" + std::to_string(bad_a) + "]: not a rotation matrix");
        if (bad_b >= 0)
          throw std::invalid_argument((one_b ? std::string("R_b") : "R_b[" + std::to_string(bad_b) + "]") +
                                      ": not a rotation matrix");
        return out;
      },
      py::arg("R_a"), py::arg("R_b"),
      "(N,) angles (rad) of R_a[i]^T R_b[i] for (N, 3, 3) rotations; R_b may be one 3x3 rotation.");

  m.def(
      "rgb_to_hue_saturation",
      [](const py::array& rgb) {
        if (!rgb.dtype().is(py::dtype::of<uint8_t>()) || rgb.ndim() != 2 || rgb.shape(1) != 3)
          throw std::invalid_argument("rgb: expected an (N, 3) uint8 array, got " + describe(rgb));
        if (rgb.shape(0) > INT32_MAX) throw std::invalid_argument("rgb: too many colours");
        const auto c = py::array_t<uint8_t, py::array::c_style>::ensure(rgb);
        const int n = static_cast<int>(c.shape(0));
        py::array_t<double> hue(n), sat(n);
        if (n == 0) return py::make_tuple(hue, sat);
        std::vector<cv::Vec3b> colours(static_cast<size_t>(n));
        std::memcpy(colours.data(), c.data(), colours.size() * 3);
        double *h = hue.mutable_data(), *s = sat.mutable_data();
        {
          py::gil_scoped_release release;
          std::vector<float> hf, sf;
          pose::hue_saturation(colours, hf, sf);
          for (int i = 0; i < n; ++i) {
            h[i] = static_cast<double>(hf[static_cast<size_t>(i)]);
            s[i] = static_cast<double>(sf[static_cast<size_t>(i)]);
          }
        }
        return py::make_tuple(hue, sat);
      },
      py::arg("rgb"),
      "(hue (N,) degrees in [0, 360), saturation (N,) in [0, 1]) of (N, 3) uint8 RGB colours "
      "(cv::cvtColor, COLOR_RGB2HSV on float input); hue 0 for greys.");
  m.def(
      "dilate_mask",
      [](const py::array& mask, int radius) {
        const bool is_bool = mask.dtype().is(py::dtype::of<bool>());
        if ((!is_bool && !mask.dtype().is(py::dtype::of<uint8_t>())) || mask.ndim() != 2)
          throw std::invalid_argument("mask: expected an HxW bool or uint8 array, got " + describe(mask));
        require_image_budget(mask, "mask");
        const int H = static_cast<int>(mask.shape(0)), W = static_cast<int>(mask.shape(1));
        const auto m8 = py::array_t<uint8_t, py::array::c_style>::ensure(mask);  // bool is one byte 0/1
        py::array_t<bool> out({static_cast<py::ssize_t>(H), static_cast<py::ssize_t>(W)});
        if (H == 0 || W == 0) return out;
        const cv::Mat src(H, W, CV_8U, const_cast<uint8_t*>(m8.data()));
        cv::Mat dst(H, W, CV_8U, out.mutable_data());  // the 0/1 bytes of the bool array
        {
          py::gil_scoped_release release;
          geometry::dilate_mask(src, radius, dst);
        }
        return out;
      },
      py::arg("mask"), py::arg("radius"),
      "HxW bool: mask dilated by a (2 radius + 1)^2 square (cv::dilate; pixels outside the image "
      "count as false). radius 0 returns a copy.");
  m.def(
      "max_filter",
      [](const py::array& image, int radius) {
        if (!image.dtype().is(py::dtype::of<double>()) || image.ndim() != 2)
          throw std::invalid_argument("image: expected an HxW float64 array, got " + describe(image));
        require_image_budget(image, "image");
        const int H = static_cast<int>(image.shape(0)), W = static_cast<int>(image.shape(1));
        const auto a = py::array_t<double, py::array::c_style>::ensure(image);
        py::array_t<double> out({static_cast<py::ssize_t>(H), static_cast<py::ssize_t>(W)});
        if (H == 0 || W == 0) return out;
        const cv::Mat src(H, W, CV_64F, const_cast<double*>(a.data()));
        cv::Mat dst(H, W, CV_64F, out.mutable_data());
        {
          py::gil_scoped_release release;
          geometry::max_filter(src, radius, dst);
        }
        return out;
      },
      py::arg("image"), py::arg("radius"),
      "HxW float64: per pixel the maximum of image over the (2 radius + 1)^2 square around it "
      "(grey dilation, cv::dilate; pixels outside the image take no part).");
}
}  // namespace posemotion::bindings
