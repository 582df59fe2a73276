// Bindings of the io component (cpp/io): the mesh type and readers, the image readers and
// writer, and the point-set readers.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "io/image_io.hpp"
#include "io/mesh.hpp"
#include "io/mesh_simplify.hpp"
#include "io/obj.hpp"
#include "io/ply.hpp"
#include "io/point_cloud.hpp"

namespace py = pybind11;

namespace posemotion::bindings {
namespace {

// Hands the decoded cv::Mat over to numpy without copying (a capsule owns it).
template <typename T>
py::array mat_to_array(cv::Mat mat) {
  auto* owner = new cv::Mat(std::move(mat));
  py::capsule free_when_done(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const auto elem = static_cast<py::ssize_t>(sizeof(T));
  std::vector<py::ssize_t> shape{owner->rows, owner->cols};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(owner->step[0]), elem * owner->channels()};
  if (owner->channels() > 1) {
    shape.push_back(owner->channels());
    strides.push_back(elem);
  }
  return py::array(py::dtype::of<T>(), shape, strides, owner->data, free_when_done);
}

// A cv::Mat header over a C-contiguous array `keep` (which the caller keeps alive).
template <typename T>
cv::Mat wrap(const py::array_t<T, py::array::c_style>& keep, int channels) {
  const int cv_depth = sizeof(T) == 1 ? CV_8U : CV_16U;
  return cv::Mat(static_cast<int>(keep.shape(0)), static_cast<int>(keep.shape(1)), CV_MAKETYPE(cv_depth, channels),
                 const_cast<T*>(keep.data()));
}

// Writes a C-contiguous copy or view of image (T: uint8 or uint16) with the GIL released.
template <typename T>
void write_as(const std::string& path, const py::array& image, int channels) {
  const auto keep = py::array_t<T, py::array::c_style>::ensure(image);
  const cv::Mat m = wrap<T>(keep, channels);
  py::gil_scoped_release release;
  io::write_png(path, m);
}

void write_png(const std::string& path, const py::array& image) {
  const bool is_u8 = image.dtype().is(py::dtype::of<uint8_t>());
  const bool is_u16 = image.dtype().is(py::dtype::of<uint16_t>());
  const bool rgb = image.ndim() == 3 && image.shape(2) == 3 && is_u8;
  const bool single = image.ndim() == 2 && (is_u8 || is_u16);
  if (!rgb && !single)
    throw std::invalid_argument("image: expected HxWx3 uint8 (RGB), HxW uint8 or HxW uint16, got " + describe(image));
  if (image.shape(0) == 0 || image.shape(1) == 0)
    throw std::invalid_argument("image: empty image, nothing to write to " + path);
  require_image_budget(image, "image");
  if (is_u8) write_as<uint8_t>(path, image, rgb ? 3 : 1);
  else write_as<uint16_t>(path, image, 1);
}

// Reads with the GIL released, then hands the image to numpy.
template <typename T>
py::array read_image(cv::Mat (*reader)(const std::string&), const std::string& path) {
  cv::Mat image;
  {
    py::gil_scoped_release release;
    image = reader(path);
  }
  return mat_to_array<T>(std::move(image));
}

py::object matrix_or_none(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& M) {
  if (M.rows() == 0) return py::none();
  return py::cast(M);
}

}  // namespace

void bind_io(py::module_& m) {
  using namespace posemotion::io;
  py::class_<Mesh>(m, "Mesh", "Triangle mesh (metres): vertices, faces, optional normals and colours.")
      .def(py::init([](const Vertices& vertices, const Faces& faces, std::optional<Normals> normals,
                       std::optional<Colors> colors) {
             Mesh mesh;
             mesh.vertices = vertices;
             mesh.faces = faces;
             if (normals) mesh.normals = *normals;
             if (colors) mesh.colors = *colors;
             validate_mesh(mesh);
             return mesh;
           }),
           py::arg("vertices"), py::arg("faces"), py::arg("normals") = py::none(), py::arg("colors") = py::none())
      .def_static(
          "load",
          [](const std::string& path, double scale) {
            py::gil_scoped_release release;
            return load_mesh(path, scale);
          },
          py::arg("path"), py::arg("scale") = 1.0,
          "Read a .ply or .obj file; coordinates are multiplied by scale (0.001: mm -> m).")
      .def_property_readonly("vertices", [](const Mesh& mesh) { return Vertices(mesh.vertices); })
      .def_property_readonly("faces", [](const Mesh& mesh) { return Faces(mesh.faces); })
      .def_property_readonly("normals",
                             [](const Mesh& mesh) -> std::optional<Normals> {
                               if (!mesh.has_normals()) return std::nullopt;
                               return mesh.normals;
                             })
      .def_property_readonly("colors",
                             [](const Mesh& mesh) -> std::optional<Colors> {
                               if (!mesh.has_colors()) return std::nullopt;
                               return mesh.colors;
                             })
      .def("is_closed_oriented", &is_closed_oriented,
           "Closed and consistently oriented after welding identical positions.")
      .def("signed_volume", &signed_volume, "Signed enclosed volume (positive: outward normals).")
      .def(
          "diameter", [](const Mesh& mesh) { return mesh_diameter(mesh.vertices); },
          "Largest distance between two vertices (exact).")
      .def(
          "cluster_vertices",
          [](const Mesh& mesh, double cell) {
            py::gil_scoped_release release;
            return cluster_vertices(mesh, cell);
          },
          py::arg("cell"), "The mesh simplified by vertex clustering in cubes of side cell (io/mesh_simplify.hpp).")
      .def(
          "save_ply",
          [](const Mesh& mesh, const std::string& path, bool binary, double scale) {
            write_ply(mesh, path, binary ? PlyFormat::kBinaryLittleEndian : PlyFormat::kAscii, scale);
          },
          py::arg("path"), py::arg("binary") = true, py::arg("scale") = 1.0,
          "Write a PLY file; coordinates are divided by scale (0.001 writes millimetres).");
  // Images cross as numpy arrays. Reading hands the cv::Mat that OpenCV decoded (after its
  // one BGR->RGB conversion) to numpy without copying; writing wraps the caller's array in a
  // cv::Mat header (one copy only when the array is not C-contiguous).
  m.def(
      "read_color", [](const std::string& path) { return read_image<uint8_t>(&read_color, path); }, py::arg("path"),
      "Read an 8-bit image as HxWx3 uint8 RGB. Raises ValueError naming the file.");
  m.def(
      "read_depth", [](const std::string& path) { return read_image<uint16_t>(&read_depth, path); }, py::arg("path"),
      "Read a single-channel 16-bit depth image as HxW uint16 (millimetres).");
  m.def("write_png", &bindings::write_png, py::arg("path"), py::arg("image"),
        "Write HxWx3 uint8 RGB, HxW uint8 or HxW uint16 as PNG.");
  m.def("read_opencv_yaml_matrix", &read_opencv_yaml_matrix, py::arg("path"), py::arg("key"),
        "A numeric entry of an OpenCV FileStorage file as a 2-D float64 array (a number is 1x1, a "
        "sequence 1xN).");

  // Point sets (io/point_cloud.hpp).
  py::class_<PointCloudData>(m, "PointCloudData", "Point set read from a PCD or PLY file.")
      .def_property_readonly(
          "points", [](const PointCloudData& d) { return d.points; },
          "(N, 3) float64 coordinates as stored in the file.")
      .def_property_readonly(
          "normals", [](const PointCloudData& d) { return matrix_or_none(d.normals); },
          "(N, 3) float64 normals, or None.")
      .def_property_readonly(
          "colors",
          [](const PointCloudData& d) -> py::object {
            if (d.colors.rows() == 0) return py::none();
            return py::cast(d.colors);
          },
          "(N, 3) uint8 RGB, or None.")
      .def_readonly("organized", &PointCloudData::organized)
      .def_readonly("width", &PointCloudData::width)
      .def_readonly("height", &PointCloudData::height)
      .def("__len__", [](const PointCloudData& d) { return d.points.rows(); });

  m.def(
      "read_point_cloud",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return read_point_cloud(path);
      },
      py::arg("path"), "Read a PCD (PCL io) or PLY point set.");
}
}  // namespace posemotion::bindings
