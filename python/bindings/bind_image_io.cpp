// Bindings of cpp/io/image_io: images cross as numpy arrays. Reading hands the cv::Mat
// that OpenCV decoded (after its one BGR->RGB conversion) to numpy without copying; a
// capsule owns it. Writing wraps the caller's array in a cv::Mat header (one copy only
// when the array is not C-contiguous).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

#include <sstream>
#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "io/image_io.hpp"

namespace py = pybind11;

namespace posemotion::bindings {
namespace {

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

std::string describe(const py::array& a) {
  std::ostringstream s;
  s << py::str(a.dtype()).cast<std::string>() << " array of shape (";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

// A cv::Mat header over a C-contiguous array `keep` (which the caller keeps alive).
template <typename T>
cv::Mat wrap(const py::array_t<T, py::array::c_style>& keep, int channels) {
  const int cv_depth = sizeof(T) == 1 ? CV_8U : CV_16U;
  return cv::Mat(static_cast<int>(keep.shape(0)), static_cast<int>(keep.shape(1)), CV_MAKETYPE(cv_depth, channels),
                 const_cast<T*>(keep.data()));
}

void write_png(const std::string& path, const py::array& image) {
  const bool is_u8 = image.dtype().is(py::dtype::of<uint8_t>());
  const bool is_u16 = image.dtype().is(py::dtype::of<uint16_t>());
  const bool rgb = image.ndim() == 3 && image.shape(2) == 3 && is_u8;
  const bool single = image.ndim() == 2 && (is_u8 || is_u16);
  if (!rgb && !single)
    throw std::invalid_argument("image: expected HxWx3 uint8 (RGB), HxW uint8 or HxW uint16, got " +
                                describe(image));
  if (image.shape(0) == 0 || image.shape(1) == 0)
    throw std::invalid_argument("image: empty image, nothing to write to " + path);
  if (image.shape(0) > INT32_MAX || image.shape(1) > INT32_MAX) throw std::invalid_argument("image: too large");
  if (is_u8) {
    const auto keep = py::array_t<uint8_t, py::array::c_style>::ensure(image);
    const cv::Mat m = wrap<uint8_t>(keep, rgb ? 3 : 1);
    py::gil_scoped_release release;
    io::write_png(path, m);
  } else {
    const auto keep = py::array_t<uint16_t, py::array::c_style>::ensure(image);
    const cv::Mat m = wrap<uint16_t>(keep, 1);
    py::gil_scoped_release release;
    io::write_png(path, m);
  }
}

}  // namespace

void bind_image_io(py::module_& m) {
  m.def(
      "read_color",
      [](const std::string& path) {
        cv::Mat rgb;
        {
          py::gil_scoped_release release;
          rgb = io::read_color(path);
        }
        return mat_to_array<uint8_t>(std::move(rgb));
      },
      py::arg("path"), "Read an 8-bit image as HxWx3 uint8 RGB. Raises ValueError naming the file.");
  m.def(
      "read_depth",
      [](const std::string& path) {
        cv::Mat depth;
        {
          py::gil_scoped_release release;
          depth = io::read_depth(path);
        }
        return mat_to_array<uint16_t>(std::move(depth));
      },
      py::arg("path"), "Read a single-channel 16-bit depth image as HxW uint16 (millimetres).");
  m.def("write_png", &write_png, py::arg("path"), py::arg("image"),
        "Write HxWx3 uint8 RGB, HxW uint8 or HxW uint16 as PNG.");
  m.def("read_opencv_yaml_matrix", &io::read_opencv_yaml_matrix, py::arg("path"), py::arg("key"),
        "A numeric entry of an OpenCV FileStorage file as a 2-D float64 array (a number is 1x1, a "
        "sequence 1xN).");
}
}  // namespace posemotion::bindings
