// Bindings of the training component (cpp/training): render + train every view in C++.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <sstream>
#include <stdexcept>
#include <vector>

#include "bindings.hpp"
#include "linemod/detector.hpp"
#include "render/camera.hpp"
#include "render/renderer.hpp"
#include "training/train_views.hpp"

namespace py = pybind11;

namespace posemotion::bindings {

void bind_training(py::module_& m) {
  m.def(
      "train_views",
      [](linemod::Detector& detector, const render::Renderer& renderer, const std::string& class_id,
         const Eigen::Matrix3d& K, std::pair<int, int> size,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& views, int threads, int pad_px,
         bool cull_back, bool auto_cull, bool shade) {
        const std::vector<Eigen::Matrix4d> poses = pose_stack(views, "views", "T_cam_obj");
        training::TrainOptions o;
        o.render.width = size.first;
        o.render.height = size.second;
        o.render.cull_back = cull_back;
        o.render.auto_cull = auto_cull;
        o.render.shade = shade;
        o.pad_px = pad_px;
        o.threads = threads;
        const render::Intrinsics k = render::intrinsics_from_matrix(K);
        std::vector<training::ViewOutcome> out;
        {
          py::gil_scoped_release release;  // the caller waits; nothing else may use the detector meanwhile
          out = training::train_views(detector, renderer, class_id, k, poses, o);
        }
        py::list ids, skipped;
        for (const auto& v : out) {
          ids.append(v.template_id);
          skipped.append(v.skipped);
        }
        return py::make_tuple(ids, skipped);
      },
      py::arg("detector"), py::arg("renderer"), py::arg("class_id"), py::arg("K"), py::arg("size"), py::arg("views"),
      py::arg("threads") = 0, py::arg("pad_px") = 6, py::arg("cull_back") = false, py::arg("auto_cull") = true,
      py::arg("shade") = true,
      "Render every view and add its template set to detector, on `threads` threads (0: all) with the GIL "
      "released; sets are appended in view order. Returns (template ids, skip reasons), id -1 for a skipped view.");
}

}  // namespace posemotion::bindings
