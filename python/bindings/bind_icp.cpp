// Bindings of the icp component (cpp/icp). Thin: convert and validate arrays, release the
// GIL, call the core.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <opencv2/core.hpp>
#include <optional>
#include <sstream>

#include "bindings.hpp"
#include "icp/covariance.hpp"
#include "icp/icp.hpp"
#include "icp/nearest.hpp"
#include "icp/point_ops.hpp"

namespace py = pybind11;

namespace posemotion::bindings {
namespace {

using icp::Points;
using RowMatrix4d = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

// HxW uint16 (scaled by depth_scale) or float32 (metres) depth image, copied into a cv::Mat.
cv::Mat to_depth(const py::object& obj) {
  py::array a = as_numeric_array(obj, "depth");
  if (a.ndim() != 2 || a.shape(0) == 0 || a.shape(1) == 0)
    throw std::invalid_argument("depth: expected a non-empty HxW image, got " + describe(a));
  require_image_budget(a, "depth");
  const int H = static_cast<int>(a.shape(0)), W = static_cast<int>(a.shape(1));
  if (a.dtype().is(py::dtype::of<uint16_t>())) {
    auto d = py::array_t<uint16_t, py::array::c_style>::ensure(a);
    return cv::Mat(H, W, CV_16U, const_cast<uint16_t*>(d.data())).clone();
  }
  if (a.dtype().is(py::dtype::of<float>())) {
    auto d = py::array_t<float, py::array::c_style>::ensure(a);
    return cv::Mat(H, W, CV_32F, const_cast<float*>(d.data())).clone();
  }
  throw std::invalid_argument(
      "depth: expected dtype uint16 (millimetres, scaled by depth_scale) "
      "or float32 (metres), got " +
      describe(a));
}

std::optional<Points> optional_normals(const py::object& obj, const std::string& name) {
  if (obj.is_none()) return std::nullopt;
  return rows_of<3>(obj, name);
}

icp::IcpMethod parse_method(const std::string& m) {
  using icp::IcpMethod;
  return parse_choice<IcpMethod>(m, "method",
                                 {{"point_to_point", IcpMethod::kPointToPoint},
                                  {"point_to_plane", IcpMethod::kPointToPlane},
                                  {"symmetric", IcpMethod::kSymmetric},
                                  {"gicp", IcpMethod::kGicp}});
}

icp::RobustKernel parse_kernel(const std::string& k) {
  using icp::RobustKernel;
  return parse_choice<RobustKernel>(k, "kernel",
                                    {{"none", RobustKernel::kNone},
                                     {"huber", RobustKernel::kHuber},
                                     {"tukey", RobustKernel::kTukey},
                                     {"cauchy", RobustKernel::kCauchy}});
}

icp::IcpOptions make_options(const std::string& method, int max_iterations, double max_distance,
                             double max_normal_angle, double rotation_tolerance, double translation_tolerance,
                             const std::string& kernel, double kernel_scale, int min_correspondences, int num_threads,
                             int normal_neighbours, int covariance_neighbours = 20, double covariance_epsilon = 1e-3) {
  icp::IcpOptions o;
  o.method = parse_method(method);
  o.max_iterations = max_iterations;
  o.max_distance = max_distance;
  o.max_normal_angle = max_normal_angle;
  o.rotation_tolerance = rotation_tolerance;
  o.translation_tolerance = translation_tolerance;
  o.kernel = parse_kernel(kernel);
  o.kernel_scale = kernel_scale;
  o.min_correspondences = min_correspondences;
  o.num_threads = thread_count(num_threads);
  o.normal_neighbours = normal_neighbours;
  o.covariance_neighbours = covariance_neighbours;
  o.covariance_epsilon = covariance_epsilon;
  icp::validate_options(o);
  return o;
}

// (N, 3, 3) array of per-point covariances (gicp).
icp::Covariances to_covariances(const py::object& obj, const std::string& name) {
  py::array a = as_numeric_array(obj, name);
  if (a.ndim() != 3 || a.shape(1) != 3 || a.shape(2) != 3)
    throw std::invalid_argument(name + ": expected an (N, 3, 3) array, got " + describe(a));
  auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  icp::Covariances C(static_cast<size_t>(d.shape(0)));
  const double* p = d.data();
  for (size_t i = 0; i < C.size(); ++i, p += 9)
    C[i] = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(p);
  return C;
}

std::optional<icp::Covariances> optional_covariances(const py::object& obj, const std::string& name) {
  if (obj.is_none()) return std::nullopt;
  return to_covariances(obj, name);
}

py::array_t<double> covariances_to_array(const icp::Covariances& C) {
  py::array_t<double> out(std::vector<py::ssize_t>{static_cast<py::ssize_t>(C.size()), 3, 3});
  double* p = out.mutable_data();
  for (size_t i = 0; i < C.size(); ++i, p += 9) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> out_i(p);
    out_i = C[i];
  }
  return out;
}

constexpr double kPi = 3.14159265358979323846;
}  // namespace

void bind_icp(py::module_& m) {
  py::class_<icp::IcpResult>(m, "IcpResult", "Result of an ICP registration.")
      .def_property_readonly(
          "T_target_source", [](const icp::IcpResult& r) { return RowMatrix4d(r.T_target_source); },
          "4x4 transform mapping source points into the target frame.")
      .def_readonly("converged", &icp::IcpResult::converged, "True only if the last update fell below both tolerances.")
      .def_readonly("iterations", &icp::IcpResult::iterations, "Updates applied.")
      .def_readonly("rmse", &icp::IcpResult::rmse, "Inlier RMS point distance (m) at the returned T.")
      .def_readonly("fitness", &icp::IcpResult::fitness, "Inliers / source points at the returned T.")
      .def_readonly("num_correspondences", &icp::IcpResult::num_correspondences)
      .def_readonly("reason", &icp::IcpResult::reason, "Why the iteration stopped.")
      .def("__repr__", [](const icp::IcpResult& r) {
        std::ostringstream s;
        s << "IcpResult(converged=" << (r.converged ? "True" : "False") << ", iterations=" << r.iterations
          << ", rmse=" << r.rmse << ", fitness=" << r.fitness << ", reason='" << r.reason << "')";
        return s.str();
      });

  m.def(
      "icp",
      [](const py::object& source, const py::object& target, const py::object& T_init, const std::string& method,
         const py::object& target_normals, int max_iterations, double max_distance, const py::object& source_normals,
         double max_normal_angle, double rotation_tolerance, double translation_tolerance, const std::string& kernel,
         double kernel_scale, int min_correspondences, int num_threads, int normal_neighbours,
         const py::object& source_covariances, const py::object& target_covariances, int covariance_neighbours,
         double covariance_epsilon) {
        const icp::IcpOptions o =
            make_options(method, max_iterations, max_distance, max_normal_angle, rotation_tolerance,
                         translation_tolerance, kernel, kernel_scale, min_correspondences, num_threads,
                         normal_neighbours, covariance_neighbours, covariance_epsilon);
        const Points src = rows_of<3>(source, "source"), tgt = rows_of<3>(target, "target");
        const Eigen::Matrix4d T0 =
            T_init.is_none() ? Eigen::Matrix4d::Identity().eval() : matrix_of<4, 4>(T_init, "T_init");
        const auto sn = optional_normals(source_normals, "source_normals");
        const auto tn = optional_normals(target_normals, "target_normals");
        const auto sc = optional_covariances(source_covariances, "source_covariances");
        const auto tc = optional_covariances(target_covariances, "target_covariances");
        py::gil_scoped_release release;
        return icp::icp(src, tgt, T0, o, sn ? &*sn : nullptr, tn ? &*tn : nullptr, sc ? &*sc : nullptr,
                        tc ? &*tc : nullptr);
      },
      py::arg("source"), py::arg("target"), py::arg("T_init") = py::none(), py::arg("method") = "point_to_plane",
      py::arg("target_normals") = py::none(), py::arg("max_iterations") = 50, py::arg("max_distance") = 0.02,
      py::kw_only(), py::arg("source_normals") = py::none(), py::arg("max_normal_angle") = kPi,
      py::arg("rotation_tolerance") = 1e-6, py::arg("translation_tolerance") = 1e-6, py::arg("kernel") = "none",
      py::arg("kernel_scale") = 0.01, py::arg("min_correspondences") = 10, py::arg("num_threads") = 0,
      py::arg("normal_neighbours") = 20, py::arg("source_covariances") = py::none(),
      py::arg("target_covariances") = py::none(), py::arg("covariance_neighbours") = 20,
      py::arg("covariance_epsilon") = 1e-3,
      "Nearest-neighbour ICP; returns IcpResult with T_target_source. method='gicp' is "
      "generalized ICP (plane-to-plane) with (N, 3, 3) covariances given or estimated from "
      "covariance_neighbours neighbours, regularised to eigenvalues (epsilon, 1, 1).");

  m.def(
      "estimate_covariances",
      [](const py::object& points, int k, double epsilon, int num_threads) {
        const Points P = rows_of<3>(points, "points");
        icp::Covariances C;
        {
          py::gil_scoped_release release;
          C = icp::estimate_covariances_knn(P, k, epsilon, thread_count(num_threads));
        }
        return covariances_to_array(C);
      },
      py::arg("points"), py::arg("k") = 20, py::arg("epsilon") = 1e-3, py::arg("num_threads") = 0,
      "Plane-regularised (eigenvalues epsilon, 1, 1) covariances from k nearest neighbours, (N, 3, 3).");

  m.def(
      "icp_projective",
      [](const py::object& source, const py::object& depth, const py::object& K, const py::object& T_init,
         double depth_scale, const std::string& method, int window, int max_iterations, double max_distance,
         const py::object& source_normals, double max_normal_angle, double rotation_tolerance,
         double translation_tolerance, const std::string& kernel, double kernel_scale, int min_correspondences,
         int num_threads, const py::object& passes) {
        const icp::IcpOptions o =
            make_options(method, max_iterations, max_distance, max_normal_angle, rotation_tolerance,
                         translation_tolerance, kernel, kernel_scale, min_correspondences, num_threads, 20);
        const Points src = rows_of<3>(source, "source");
        const cv::Mat d = to_depth(depth);
        const Eigen::Matrix3d Km = matrix_of<3, 3>(K, "K");
        const Eigen::Matrix4d T0 = matrix_of<4, 4>(T_init, "T_init");
        const auto sn = optional_normals(source_normals, "source_normals");
        std::vector<double> fractions{1.0};
        if (!passes.is_none()) {
          const py::array a = as_numeric_array(passes, "passes");
          if (a.ndim() != 1)
            throw std::invalid_argument("passes: expected a sequence of fractions, got " + describe(a));
          const auto f = DoubleArray::ensure(a);
          fractions.assign(f.data(), f.data() + f.shape(0));
        }
        py::gil_scoped_release release;
        return icp::icp_projective_passes(src, d, Km, depth_scale, T0, o, fractions, window, sn ? &*sn : nullptr);
      },
      py::arg("source"), py::arg("depth"), py::arg("K"), py::arg("T_init"), py::arg("depth_scale") = 0.001,
      py::arg("method") = "point_to_plane", py::arg("window") = 1, py::arg("max_iterations") = 30,
      py::arg("max_distance") = 0.02, py::kw_only(), py::arg("source_normals") = py::none(),
      py::arg("max_normal_angle") = kPi, py::arg("rotation_tolerance") = 1e-6, py::arg("translation_tolerance") = 1e-6,
      py::arg("kernel") = "none", py::arg("kernel_scale") = 0.01, py::arg("min_correspondences") = 10,
      py::arg("num_threads") = 0, py::arg("passes") = py::none(),
      "Projective ICP of source points against a depth image; result is T_cam_source. passes: fractions of "
      "max_distance, one pass each from the previous result (the depth region and its normals are shared; "
      "iterations are summed); default one pass.");

  m.def(
      "depth_to_points",
      [](const py::object& depth, const py::object& K, double depth_scale, bool organized) {
        const cv::Mat d = to_depth(depth);
        const Eigen::Matrix3d Km = matrix_of<3, 3>(K, "K");
        Points P;
        {
          py::gil_scoped_release release;
          P = icp::depth_to_points(d, Km, depth_scale, organized);
        }
        py::array_t<double> out(std::vector<py::ssize_t>{P.rows(), 3});
        if (P.rows() > 0) std::memcpy(out.mutable_data(), P.data(), sizeof(double) * static_cast<size_t>(P.size()));
        if (organized) out = out.reshape(std::vector<py::ssize_t>{d.rows, d.cols, 3});
        return out;
      },
      py::arg("depth"), py::arg("K"), py::arg("depth_scale") = 0.001, py::arg("organized") = false);

  m.def(
      "estimate_normals_knn",
      [](const py::object& points, int k, const py::object& viewpoint, int num_threads) {
        const Points P = rows_of<3>(points, "points");
        const Eigen::Vector3d vp =
            matrix_of<3, 1>(py::array(py::array::ensure(viewpoint)).attr("reshape")(3, 1), "viewpoint");
        py::gil_scoped_release release;
        return icp::estimate_normals_knn(P, k, vp, thread_count(num_threads));
      },
      py::arg("points"), py::arg("k") = 20, py::arg("viewpoint") = py::make_tuple(0.0, 0.0, 0.0),
      py::arg("num_threads") = 0);

  m.def(
      "estimate_normals_organized",
      [](const py::object& points, const py::object& viewpoint, double max_depth_jump) {
        py::array a = as_numeric_array(points, "points");
        if (a.ndim() != 3 || a.shape(2) != 3)
          throw std::invalid_argument("points: expected an organized (H, W, 3) array, got " + describe(a));
        require_image_budget(a, "points");
        const int H = static_cast<int>(a.shape(0)), W = static_cast<int>(a.shape(1));
        const Points P = rows_of<3>(a.attr("reshape")(-1, 3), "points");
        const Eigen::Vector3d vp =
            matrix_of<3, 1>(py::array(py::array::ensure(viewpoint)).attr("reshape")(3, 1), "viewpoint");
        Points N;
        {
          py::gil_scoped_release release;
          N = icp::estimate_normals_organized(P, H, W, vp, max_depth_jump);
        }
        return py::cast(N).attr("reshape")(H, W, 3);
      },
      py::arg("points"), py::arg("viewpoint"), py::arg("max_depth_jump") = 0.05);

  m.def(
      "voxel_downsample",
      [](const py::object& points, double voxel_size, const py::object& normals) -> py::object {
        const Points P = rows_of<3>(points, "points");
        const auto n = optional_normals(normals, "normals");
        Points out, out_n;
        {
          py::gil_scoped_release release;
          out = icp::voxel_downsample(P, voxel_size, n ? &*n : nullptr, n ? &out_n : nullptr);
        }
        if (n) return py::make_tuple(out, out_n);
        return py::cast(out);
      },
      py::arg("points"), py::arg("voxel_size"), py::arg("normals") = py::none());
  m.def(
      "nearest_distances",
      [](const py::object& query, const py::object& points, int num_threads) {
        const Points Q = rows_of<3>(query, "query", true), P = rows_of<3>(points, "points", true);
        py::gil_scoped_release release;
        return icp::nearest_distances(Q, P, thread_count(num_threads));
      },
      py::arg("query"), py::arg("points"), py::arg("num_threads") = 0,
      "(N,) float64: for each query point the distance (m) to its nearest neighbour among points "
      "(k-d tree; inf when points is empty).");
}

}  // namespace posemotion::bindings
