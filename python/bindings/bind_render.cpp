// Bindings of the render component (cpp/render): the rasterizer and view sampling.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "bindings.hpp"
#include "io/mesh.hpp"
#include "render/camera.hpp"
#include "render/renderer.hpp"
#include "render/views.hpp"

namespace py = pybind11;

namespace posemotion::bindings {
namespace {
using render::RenderOptions;
using render::RenderResult;

// Hands a crop (h x w [x channels]) over to a new array. Full frames are assembled lazily
// in Python (posemotion.render.RenderResult): materialising the five 640x480 outputs
// (6.7 MB) costs more than rendering them.
template <typename T>
py::array_t<T> image(std::vector<T>&& data, const RenderResult& r, int channels) {
  std::vector<py::ssize_t> shape{r.height, r.width};
  if (channels > 1) shape.push_back(channels);
  // The array takes over the vector's buffer (no copy; freed with the array).
  auto* owner = new std::vector<T>(std::move(data));
  py::capsule free_when_done(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owner->data(), free_when_done);
}

py::dict to_dict(RenderResult&& r, const RenderOptions& o) {
  py::dict d;
  d["depth"] = image(std::move(r.depth), r, 1);
  d["depth_mm"] = image(std::move(r.depth_mm), r, 1);
  d["mask"] = image(std::move(r.mask), r, 1);
  d["normals"] = o.normals ? py::object(image(std::move(r.normals), r, 3)) : py::object(py::none());
  d["color"] = o.color ? py::object(image(std::move(r.color), r, 3)) : py::object(py::none());
  d["bbox"] = py::make_tuple(r.x0, r.y0, r.width, r.height);
  d["image_size"] = py::make_tuple(r.image_width, r.image_height);
  return d;
}

RenderOptions options(std::pair<int, int> size, double znear, bool cull_back, bool auto_cull, bool shade, bool normals,
                      bool color) {
  RenderOptions o;
  o.auto_cull = auto_cull;
  o.width = size.first;
  o.height = size.second;
  o.znear = znear;
  o.cull_back = cull_back;
  o.shade = shade;
  o.normals = normals;
  o.color = color;
  render::validate_options(o);
  return o;
}

}  // namespace

void bind_render(py::module_& m) {
  using namespace posemotion::render;
  m.attr("RENDER_DEFAULT_GREY") = static_cast<int>(kDefaultGrey);
  m.attr("RENDER_AMBIENT") = static_cast<double>(kAmbient);
  py::class_<Renderer>(m, "Renderer", "CPU rasterizer bound to one mesh (thread-safe).")
      .def(py::init<const io::Mesh&>(), py::arg("mesh"))
      .def_property_readonly("face_count", &Renderer::face_count)
      .def_property_readonly("closed_outward", &Renderer::closed_outward,
                             "Whether auto_cull culls back faces for this mesh.")
      .def(
          "render",
          [](const Renderer& self, const Eigen::Matrix4d& T, const Eigen::Matrix3d& K, std::pair<int, int> size,
             double znear, bool cull_back, bool auto_cull, bool shade, bool normals, bool color) {
            const RenderOptions o = options(size, znear, cull_back, auto_cull, shade, normals, color);
            const Intrinsics k = intrinsics_from_matrix(K);
            RenderResult r;
            {
              py::gil_scoped_release release;
              r = self.render(T, k, o);
            }
            return to_dict(std::move(r), o);
          },
          py::arg("T_cam_obj"), py::arg("K"), py::arg("size"), py::arg("znear") = 0.01, py::arg("cull_back") = false,
          py::arg("auto_cull") = false, py::arg("shade") = true, py::arg("normals") = true, py::arg("color") = true,
          "Render one pose; returns the crop (bbox) of depth, depth_mm, mask, normals, color.")
      .def(
          "render_many",
          [](const Renderer& self, const py::array_t<double, py::array::c_style | py::array::forcecast>& T,
             const Eigen::Matrix3d& K, std::pair<int, int> size, double znear, bool cull_back, bool auto_cull,
             bool shade, bool normals, bool color, int threads) {
            const RenderOptions o = options(size, znear, cull_back, auto_cull, shade, normals, color);
            const Intrinsics k = intrinsics_from_matrix(K);
            const std::vector<Eigen::Matrix4d> poses = pose_stack(T, "T_cam_obj", "poses");
            std::vector<RenderResult> results;
            {
              py::gil_scoped_release release;
              results = self.render_many(poses, k, o, threads);
            }
            py::list out;
            for (auto& r : results) out.append(to_dict(std::move(r), o));
            return out;
          },
          py::arg("T_cam_obj"), py::arg("K"), py::arg("size"), py::arg("znear") = 0.01, py::arg("cull_back") = false,
          py::arg("auto_cull") = false, py::arg("shade") = true, py::arg("normals") = true, py::arg("color") = true,
          py::arg("threads") = 0, "Render (N, 4, 4) poses on `threads` threads (0: all) with the GIL released; crops.");

  m.def(
      "icosphere_directions",
      [](int k) {
        const auto d = icosphere_directions(k);
        Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> out(static_cast<Eigen::Index>(d.size()), 3);
        for (size_t i = 0; i < d.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = d[i].transpose();
        return out;
      },
      py::arg("subdivisions"), "Unit directions of a subdivided icosahedron (10 4^k + 2).");
  m.def("look_at_origin", &look_at_origin, py::arg("position"), py::arg("inplane") = 0.0,
        "T_cam_obj of a camera at position (object frame) looking at the origin, object +z up; inplane in radians.");
  m.def(
      "sample_views",
      [](const std::string& method, int n, int subdivisions, double min_elevation, double max_elevation,
         const std::vector<double>& radii, const std::vector<double>& inplane) {
        ViewSpec spec;
        spec.method = method;
        spec.n = n;
        spec.subdivisions = subdivisions;
        spec.min_elevation = min_elevation;
        spec.max_elevation = max_elevation;
        spec.radii = radii;
        spec.inplane = inplane;
        const ViewSet set = sample_views(spec);
        py::array_t<double> poses({static_cast<py::ssize_t>(set.T_cam_obj.size()), py::ssize_t{4}, py::ssize_t{4}});
        double* p = poses.mutable_data();
        for (size_t i = 0; i < set.T_cam_obj.size(); ++i) {
          Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(p + 16 * i) = set.T_cam_obj[i];
        }
        Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> dirs(static_cast<Eigen::Index>(set.directions.size()),
                                                                       3);
        for (size_t i = 0; i < set.directions.size(); ++i)
          dirs.row(static_cast<Eigen::Index>(i)) = set.directions[i].transpose();
        py::dict d;
        d["T_cam_obj"] = poses;
        d["directions"] = dirs;
        d["direction_index"] =
            py::array_t<int>(static_cast<py::ssize_t>(set.direction_index.size()), set.direction_index.data());
        d["radius_index"] =
            py::array_t<int>(static_cast<py::ssize_t>(set.radius_index.size()), set.radius_index.data());
        d["inplane_index"] =
            py::array_t<int>(static_cast<py::ssize_t>(set.inplane_index.size()), set.inplane_index.data());
        return d;
      },
      py::arg("method"), py::arg("n"), py::arg("subdivisions"), py::arg("min_elevation"), py::arg("max_elevation"),
      py::arg("radii"), py::arg("inplane"),
      "Camera poses over a sphere band (radians, metres); see posemotion.views.sample_views.");
}
}  // namespace posemotion::bindings
