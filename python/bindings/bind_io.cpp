// Bindings of the io component (cpp/io): the mesh type and the mesh readers.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "bindings.hpp"
#include "io/mesh.hpp"
#include "io/obj.hpp"
#include "io/ply.hpp"

namespace py = pybind11;

namespace posemotion::bindings {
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
           py::arg("vertices"), py::arg("faces"), py::arg("normals") = py::none(),
           py::arg("colors") = py::none())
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
      .def_property_readonly("normals", [](const Mesh& mesh) -> std::optional<Normals> {
        if (!mesh.has_normals()) return std::nullopt;
        return mesh.normals;
      })
      .def_property_readonly("colors", [](const Mesh& mesh) -> std::optional<Colors> {
        if (!mesh.has_colors()) return std::nullopt;
        return mesh.colors;
      })
      .def("is_closed_oriented", &is_closed_oriented,
           "Closed and consistently oriented after welding identical positions.")
      .def("signed_volume", &signed_volume, "Signed enclosed volume (positive: outward normals).")
      .def("diameter", [](const Mesh& mesh) { return mesh_diameter(mesh.vertices); },
           "Largest distance between two vertices (exact).")
      .def(
          "save_ply",
          [](const Mesh& mesh, const std::string& path, bool binary, double scale) {
            write_ply(mesh, path, binary ? PlyFormat::kBinaryLittleEndian : PlyFormat::kAscii, scale);
          },
          py::arg("path"), py::arg("binary") = true, py::arg("scale") = 1.0,
          "Write a PLY file; coordinates are divided by scale (0.001 writes millimetres).");
}
}  // namespace posemotion::bindings
