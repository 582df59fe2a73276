// posemotion._core: the private extension module. Each area binds itself in its
// own bind_<area>.cpp; this file only assembles them.
#include <pybind11/pybind11.h>

#include <opencv2/core.hpp>

#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "posemotion C++ core (private; use the posemotion package)";
  m.attr("__version__") = POSEMOTION_VERSION_STRING;
  m.attr("MAX_IMAGE_PIXELS") = posemotion::bindings::kMaxImagePixels;
  m.attr("MAX_POINTS") = posemotion::bindings::kMaxPoints;
  m.attr("MAX_THREADS") = posemotion::bindings::kMaxThreads;
  m.attr("PYBIND11_VERSION") = PYBIND11_VERSION_MAJOR * 100 + PYBIND11_VERSION_MINOR;
  // OpenCV's allocation failures become MemoryError, like std::bad_alloc (pybind11's own
  // translation); any other cv::Exception escaping the core is a RuntimeError with its text.
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cv::Exception& e) {
      PyErr_SetString(e.code == cv::Error::StsNoMem ? PyExc_MemoryError : PyExc_RuntimeError, e.what());
    }
  });
  posemotion::bindings::bind_geometry(m);
  // io before render and training: their signatures name the Mesh class bound there
  posemotion::bindings::bind_io(m);
  posemotion::bindings::bind_motion(m);
  posemotion::bindings::bind_linemod(m);
  posemotion::bindings::bind_render(m);
  posemotion::bindings::bind_icp(m);
  posemotion::bindings::bind_pose(m);
  posemotion::bindings::bind_training(m);
}
