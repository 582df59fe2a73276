// Bindings of the motion component (cpp/motion). Nothing is bound yet.
#include "bindings.hpp"

namespace posemotion::bindings {
void bind_motion(pybind11::module_& m) { (void)m; }
}  // namespace posemotion::bindings
