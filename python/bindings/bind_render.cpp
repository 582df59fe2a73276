// Bindings of the render component (cpp/render). Nothing is bound yet.
#include "bindings.hpp"

namespace posemotion::bindings {
void bind_render(pybind11::module_& m) { (void)m; }
}  // namespace posemotion::bindings
