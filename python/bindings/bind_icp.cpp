// Bindings of the icp component (cpp/icp). Nothing is bound yet.
#include "bindings.hpp"

namespace posemotion::bindings {
void bind_icp(pybind11::module_& m) { (void)m; }
}  // namespace posemotion::bindings
