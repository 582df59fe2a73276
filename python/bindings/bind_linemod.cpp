// Bindings of the linemod component (cpp/linemod): posemotion._core.LinemodDetector and its
// result types, re-exported as posemotion.linemod.{Detector, Match, LearnResult}.
// Thin: converts numpy arrays (checking dtype and shape, naming the argument), calls the core
// with the GIL released.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <opencv2/core.hpp>

#include "bindings.hpp"
#include "linemod/detector.hpp"
#include "linemod/opencv_yaml.hpp"
#include "linemod/quantize.hpp"

namespace py = pybind11;
using namespace posemotion::linemod;

namespace {
using posemotion::bindings::describe;
using posemotion::bindings::matrix_of;

py::array as_array(const py::object& o, const std::string& name) {
  if (!py::isinstance<py::array>(o)) throw std::invalid_argument(name + ": expected a numpy array");
  return o.cast<py::array>();
}

// An image over a numpy array's own buffer when that is C-contiguous (no copy); `keep` holds the
// array (or the one contiguous copy of a strided one) and must outlive every use of `mat`.
struct ImageView {
  py::array keep;
  cv::Mat mat;
};

ImageView view_of(const py::array& a, int type, const std::string& name) {
  posemotion::bindings::require_image_budget(a, name);
  py::array c = py::array::ensure(a, py::array::c_style);
  return {c, cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), type, const_cast<void*>(c.data()))};
}

ImageView color_view(const py::object& o) {
  py::array a = as_array(o, "color");
  if (!a.dtype().is(py::dtype::of<uint8_t>()) || a.ndim() != 3 || a.shape(2) != 3)
    throw std::invalid_argument("color: expected an HxWx3 uint8 RGB array, got " + describe(a));
  return view_of(a, CV_8UC3, "color");
}

ImageView depth_view(const py::object& o) {
  if (o.is_none()) return {};
  py::array a = as_array(o, "depth");
  if (!a.dtype().is(py::dtype::of<uint16_t>()) || a.ndim() != 2)
    throw std::invalid_argument("depth: expected an HxW uint16 array in millimetres, got " + describe(a));
  return view_of(a, CV_16U, "depth");
}

ImageView mask_view(const py::object& o) {
  py::array a = as_array(o, "mask");
  const bool is_bool = a.dtype().is(py::dtype::of<bool>());
  if ((!is_bool && !a.dtype().is(py::dtype::of<uint8_t>())) || a.ndim() != 2)
    throw std::invalid_argument("mask: expected an HxW uint8 or bool array, got " + describe(a));
  return view_of(a, CV_8U, "mask");  // bool is one byte, 0 or 1
}

template <int N>
std::optional<Eigen::Matrix<double, N, N>> matrix(const py::object& o, const std::string& name) {
  if (o.is_none()) return std::nullopt;
  return matrix_of<N, N>(o, name);
}

// A frame over the caller's arrays; the views keep them alive (destroy it with the GIL held).
struct FrameView {
  ImageView color, depth;
  Frame frame;
};

FrameView frame_of(const py::object& color, const py::object& depth, const py::object& K) {
  FrameView v{color_view(color), depth_view(depth), {}};
  v.frame = Frame{v.color.mat, v.depth.mat, matrix<3>(K, "K")};
  return v;
}

py::array_t<uint16_t> to_numpy(const cv::Mat& m) {
  py::array_t<uint16_t> out({m.rows, m.cols});
  for (int r = 0; r < m.rows; ++r) std::memcpy(out.mutable_data(r, 0), m.ptr<uint16_t>(r), m.cols * sizeof(uint16_t));
  return out;
}

std::vector<std::string> class_list(const py::object& o) {
  if (o.is_none()) return {};
  if (py::isinstance<py::str>(o)) return {o.cast<std::string>()};
  if (!py::isinstance<py::iterable>(o))
    throw py::type_error("class_ids: expected a class-id string or a list of them, got " +
                         py::str(py::type::of(o)).cast<std::string>());
  std::vector<std::string> out;
  for (const py::handle item : o) {
    if (!py::isinstance<py::str>(item))
      throw py::type_error("class_ids: expected class-id strings, got " + py::repr(item).cast<std::string>() + " of " +
                           py::str(py::type::of(item)).cast<std::string>());
    out.push_back(item.cast<std::string>());
  }
  return out;
}

py::dict template_info(const Detector& det, int id) {
  const TemplateSet& ts = det.template_set(id);
  py::dict d;
  d["class_id"] = ts.class_id;
  d["offset"] = py::make_tuple(ts.offset_x, ts.offset_y);
  d["width"] = ts.width;
  d["height"] = ts.height;
  d["T_cam_obj"] = ts.has_pose ? py::cast(ts.T_cam_obj) : py::none();
  d["K"] = ts.has_K ? py::cast(ts.K) : py::none();
  py::list levels;
  const size_t M = det.settings().modalities.size();
  for (size_t i = 0; i < ts.templates.size(); ++i) {
    const Template& t = ts.templates[i];
    const py::ssize_t n = static_cast<py::ssize_t>(t.features.size());
    py::array_t<int32_t> x(n), y(n), label(n), depth(n);
    py::array_t<float> angle(n);
    for (py::ssize_t k = 0; k < n; ++k) {
      const Feature& f = t.features[k];
      x.mutable_at(k) = f.x;
      y.mutable_at(k) = f.y;
      label.mutable_at(k) = f.label;
      angle.mutable_at(k) = f.angle;
      depth.mutable_at(k) = f.depth_mm;
    }
    py::dict td;
    td["modality"] = modality_name(t.modality);
    td["level"] = t.level;
    td["width"] = t.width;
    td["height"] = t.height;
    td["x"] = x;
    td["y"] = y;
    td["label"] = label;
    td["angle"] = angle;
    td["depth_mm"] = depth;
    levels.append(td);
    (void)M;
  }
  d["templates"] = levels;
  return d;
}

}  // namespace

namespace posemotion::bindings {
void bind_linemod(py::module_& m) {
  py::class_<Match>(m, "LinemodMatch", "One detection: top-left (x, y) of the template box, level-0 pixels.")
      .def_readonly("x", &Match::x)
      .def_readonly("y", &Match::y)
      .def_readonly("width", &Match::width)
      .def_readonly("height", &Match::height)
      .def_readonly("similarity", &Match::similarity, "percent of the template set's maximum raw score")
      .def_readonly("raw", &Match::raw, "raw sum of the per-feature lookup-table scores")
      .def_readonly("class_id", &Match::class_id)
      .def_readonly("template_id", &Match::template_id)
      .def("__repr__", [](const Match& mt) {
        return "Match(class_id='" + mt.class_id + "', template_id=" + std::to_string(mt.template_id) +
               ", x=" + std::to_string(mt.x) + ", y=" + std::to_string(mt.y) +
               ", similarity=" + std::to_string(mt.similarity) + ", raw=" + std::to_string(mt.raw) + ")";
      });
  py::class_<LearnResult>(m, "LinemodLearnResult")
      .def_readonly("added", &LearnResult::added)
      .def_readonly("template_id", &LearnResult::template_id)
      .def_readonly("best_similarity", &LearnResult::best_similarity)
      .def_readonly("reason", &LearnResult::reason)
      .def("__repr__", [](const LearnResult& r) {
        return std::string("LearnResult(added=") + (r.added ? "True" : "False") +
               ", template_id=" + std::to_string(r.template_id) + ", reason='" + r.reason + "')";
      });
  m.def("linemod_color_name", &color_name, py::arg("label"), "Name of a colour-name label (0..10).");
  m.def(
      "_linemod_image_address",
      [](const py::object& image, const std::string& kind) {
        if (kind != "color" && kind != "depth" && kind != "mask")
          throw std::invalid_argument("kind: expected 'color', 'depth' or 'mask', got '" + kind + "'");
        const ImageView v = kind == "color"   ? color_view(image)
                            : kind == "depth" ? depth_view(image)
                                              : mask_view(image);
        return reinterpret_cast<uintptr_t>(v.mat.data);
      },
      py::arg("image"), py::arg("kind"),
      "For tests: the address of the pixels the detector reads for `image` (kind: color, depth or "
      "mask); the array's own buffer when it is C-contiguous, else a copy's.");

  py::class_<Detector>(m, "LinemodDetector", "LINEMOD detector (see posemotion.linemod).")
      .def(py::init([](const std::vector<std::string>& modalities, const std::vector<int>& T, int num_features,
                       int min_features, float weak_threshold, float strong_threshold, int max_depth_mm,
                       int depth_jump_mm, bool opencv_parity, int num_threads, float nms_iou) {
             Settings s;
             s.modalities.clear();
             for (const std::string& name : modalities) s.modalities.push_back(modality_from_name(name));
             s.T = T;
             s.num_features = num_features;
             s.min_features = min_features;
             s.weak_threshold = weak_threshold;
             s.strong_threshold = strong_threshold;
             s.max_depth_mm = max_depth_mm;
             s.depth_jump_mm = depth_jump_mm;
             s.opencv_parity = opencv_parity;
             s.num_threads = num_threads;
             s.nms_iou = nms_iou;
             return Detector(s);
           }),
           py::arg("modalities") = std::vector<std::string>{"color_gradient"}, py::arg("T") = std::vector<int>{5, 8},
           py::arg("num_features") = 63, py::kw_only(), py::arg("min_features") = 0, py::arg("weak_threshold") = 10.0f,
           py::arg("strong_threshold") = 55.0f, py::arg("max_depth_mm") = 2000, py::arg("depth_jump_mm") = 50,
           py::arg("opencv_parity") = false, py::arg("num_threads") = 1, py::arg("nms_iou") = 0.5f)
      .def_property_readonly("modalities",
                             [](const Detector& d) {
                               std::vector<std::string> out;
                               for (Modality mo : d.settings().modalities) out.push_back(modality_name(mo));
                               return out;
                             })
      .def_property_readonly("T", [](const Detector& d) { return d.settings().T; })
      .def_property_readonly("num_features", [](const Detector& d) { return d.settings().num_features; })
      .def_property_readonly("opencv_parity", [](const Detector& d) { return d.settings().opencv_parity; })
      .def_property(
          "num_threads", [](const Detector& d) { return d.settings().num_threads; }, &Detector::set_num_threads)
      .def_property_readonly("class_ids", &Detector::class_ids)
      .def(
          "num_templates",
          [](const Detector& d, const py::object& cls) {
            return cls.is_none() ? d.num_templates() : d.num_templates(cls.cast<std::string>());
          },
          py::arg("class_id") = py::none())
      .def(
          "add_template",
          [](Detector& d, const std::string& cls, const py::object& color, const py::object& mask,
             const py::object& depth, const py::object& K, const py::object& T_cam_obj) {
            const FrameView f = frame_of(color, depth, K);
            const ImageView mk = mask_view(mask);
            const auto pose = matrix<4>(T_cam_obj, "T_cam_obj");
            py::gil_scoped_release release;
            return d.add_template(cls, f.frame, mk.mat, pose);
          },
          py::arg("class_id"), py::arg("color"), py::arg("mask"), py::arg("depth") = py::none(),
          py::arg("K") = py::none(), py::arg("T_cam_obj") = py::none())
      .def(
          "match",
          [](const Detector& d, const py::object& color, const py::object& depth, const py::object& K, float threshold,
             const py::object& class_ids, bool nms) {
            const FrameView f = frame_of(color, depth, K);
            const std::vector<std::string> cls = class_list(class_ids);
            py::gil_scoped_release release;
            return d.match(f.frame, threshold, cls, nms);
          },
          py::arg("color"), py::arg("depth") = py::none(), py::arg("K") = py::none(), py::arg("threshold") = 80.0f,
          py::arg("class_ids") = py::none(), py::arg("nms") = true)
      .def(
          "similarity",
          [](const Detector& d, int id, const py::object& color, const py::object& depth, const py::object& K, int x,
             int y) {
            const FrameView f = frame_of(color, depth, K);
            py::gil_scoped_release release;
            return d.similarity(id, f.frame, x, y);
          },
          py::arg("template_id"), py::arg("color"), py::arg("depth") = py::none(), py::arg("K") = py::none(),
          py::kw_only(), py::arg("x"), py::arg("y"))
      .def(
          "learn",
          [](Detector& d, const std::string& cls, const py::object& color, const py::object& mask,
             const py::object& depth, const py::object& K, float t_low, float t_high, const py::object& T_cam_obj) {
            const FrameView f = frame_of(color, depth, K);
            const ImageView mk = mask_view(mask);
            const auto pose = matrix<4>(T_cam_obj, "T_cam_obj");
            py::gil_scoped_release release;
            return d.learn(cls, f.frame, mk.mat, t_low, t_high, pose);
          },
          py::arg("class_id"), py::arg("color"), py::arg("mask"), py::arg("depth") = py::none(),
          py::arg("K") = py::none(), py::arg("t_low") = 70.0f, py::arg("t_high") = 90.0f,
          py::arg("T_cam_obj") = py::none())
      .def(
          "quantize",
          [](const Detector& d, const py::object& color, const py::object& depth, const py::object& K) {
            const FrameView f = frame_of(color, depth, K);
            const std::vector<cv::Mat> q = d.quantize(f.frame);
            py::dict out;
            for (size_t i = 0; i < q.size(); ++i) out[modality_name(d.settings().modalities[i])] = to_numpy(q[i]);
            return out;
          },
          py::arg("color"), py::arg("depth") = py::none(), py::arg("K") = py::none())
      .def("template_info", &template_info, py::arg("template_id"))
      .def("save", &Detector::save, py::arg("path"))
      .def_static("load", &Detector::load, py::arg("path"))
      .def("save_opencv", &save_opencv, py::arg("directory"),
           "Writes the templates in the YAML layout of OpenCV's cv::linemod into `directory` (created when "
           "missing): detector.yml (pyramid_levels, T, modalities, as Detector::write) and one "
           "templates_<class_id>.yml per class (as writeClasses). cv2 reads them with "
           "``fs = cv2.FileStorage(directory + '/detector.yml', cv2.FILE_STORAGE_READ)``, "
           "``det = cv2.linemod.Detector(); det.read(fs.root())`` and "
           "``det.readClasses(class_ids, directory + '/templates_%s.yml')`` (no '%' in `directory`), and then "
           "finds the same matches with the same similarities as match(..., nms=False) (OpenCV has no NMS and "
           "numbers templates per class). What "
           "OpenCV's format lacks (class order, global template ids, offsets, T_cam_obj, K, feature angles and "
           "depths, min_features, nms_iou, num_threads) is stored under keys named posemotion, which OpenCV "
           "ignores. Only a parity-mode detector (opencv_parity=True) with the color_gradient modality is "
           "representable; anything else, or a class id with a slash or backslash in it, raises ValueError.")
      .def_static("load_opencv", &load_opencv, py::arg("directory"),
                  "Reads a directory written by save_opencv, or by cv::linemod (Detector::write into "
                  "detector.yml, writeClasses(directory + '/templates_%s.yml'); .yml.gz too), into a "
                  "parity-mode detector. Classes: the list save_opencv stored, else every templates_*.yml "
                  "sorted by class id (OpenCV's order), template ids numbered class after class. Sets "
                  "written by OpenCV have offset (0, 0), no T_cam_obj or K, feature angles and depths 0. A "
                  "missing or malformed file, a wrong type, an out-of-range value, or a modality other than "
                  "ColorGradient raises ValueError naming the file and the entry.")
      .def("merge", &Detector::merge, py::arg("other"),
           "Appends every template set of `other` in its order (ids continue after this detector's): "
           "detectors trained apart, one per object, merge into the one that training them one after the "
           "other gives. Raises ValueError when the settings that shape templates (all but num_threads) "
           "differ.")
      .def(
          "copy", [](const Detector& d, bool templates) { return templates ? Detector(d) : Detector(d.settings()); },
          py::arg("templates") = true,
          "A new detector with the same settings and, unless templates=False, the same template sets.")
      .def(py::pickle(
          [](const Detector& d) {
            const std::vector<std::uint8_t> bytes = d.serialize();
            return py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size());
          },
          [](const py::bytes& state) {
            const std::string bytes = state;
            return Detector::deserialize(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(),
                                         "pickled LinemodDetector");
          }))
      .def("__len__", [](const Detector& d) { return d.num_templates(); });
}
}  // namespace posemotion::bindings
