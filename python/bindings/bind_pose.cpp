// Bindings of the pose component (cpp/pose). Nothing is bound yet.
#include "bindings.hpp"

namespace posemotion::bindings {
void bind_pose(pybind11::module_& m) { (void)m; }
}  // namespace posemotion::bindings
