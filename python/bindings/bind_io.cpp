// Bindings of the io component (cpp/io). Nothing is bound yet.
#include "bindings.hpp"

namespace posemotion::bindings {
void bind_io(pybind11::module_& m) { (void)m; }
}  // namespace posemotion::bindings
