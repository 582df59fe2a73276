#pragma once
// Thread count for the OpenMP loops of the icp component.
#ifdef _OPENMP
#include <omp.h>
#endif

namespace posemotion::icp {
// num_threads <= 0 means "all the OpenMP runtime offers"; without OpenMP always 1.
inline int resolve_threads(int num_threads) {
#ifdef _OPENMP
  return num_threads > 0 ? num_threads : omp_get_max_threads();
#else
  (void)num_threads;
  return 1;
#endif
}
}  // namespace posemotion::icp
