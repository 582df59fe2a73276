// Bindings of the linemod component (cpp/linemod). Nothing is bound yet.
#include "bindings.hpp"

namespace posemotion::bindings {
void bind_linemod(pybind11::module_& m) { (void)m; }
}  // namespace posemotion::bindings
