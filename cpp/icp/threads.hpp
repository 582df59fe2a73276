#pragma once
// Thread count for the OpenMP loops of the icp component.
#ifdef _OPENMP
#include <omp.h>
#endif

namespace posemotion::icp {
// num_threads <= 0 means "all the OpenMP runtime offers"; without OpenMP always 1. A request
// beyond the processors is capped there: more threads cannot be faster, and a huge count
// (num_threads=100000) would exhaust the thread stacks before the loop starts.
inline int resolve_threads(int num_threads) {
#ifdef _OPENMP
  if (num_threads <= 0) return omp_get_max_threads();
  return num_threads < omp_get_num_procs() ? num_threads : omp_get_num_procs();
#else
  (void)num_threads;
  return 1;
#endif
}
}  // namespace posemotion::icp
