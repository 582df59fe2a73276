#pragma once
// Processor features for run-time dispatch of the SIMD kernels (x86): each is queried once.
// Kernels are compiled with __attribute__((target(...))) and chosen by these, so one binary
// runs on processors with and without AVX2.
namespace posemotion::geometry {

inline bool cpu_has_avx2() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
}

inline bool cpu_has_ssse3() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("ssse3") != 0;
  }();
  return yes;
}

}  // namespace posemotion::geometry
