# posemotion: C++17 core (cpp/), one pybind11 binding layer (python/bindings/),
# GoogleTest suites (tests/cpp/). Built by scikit-build-core for the wheel and by
# plain CMake for the C++ tests (see Makefile).
cmake_minimum_required(VERSION 3.18)
# C is enabled as well: Debian's PCL config pulls in VTK, whose config needs MPI::MPI_C.
project(posemotion VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(POSEMOTION_BUILD_PYTHON "Build the posemotion._core extension" ${SKBUILD})
option(POSEMOTION_BUILD_TESTS "Build the GoogleTest suites" OFF)
option(POSEMOTION_BUILD_BENCHMARKS "Build the C++ benchmark executables (compare with OpenCV/PCL)" OFF)
option(POSEMOTION_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(POSEMOTION_WITH_PCL "Use PCL for PCD reading" ON)
option(POSEMOTION_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; implies ASan + UBSan)" OFF)

if(POSEMOTION_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(POSEMOTION_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "POSEMOTION_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(OpenMP COMPONENTS CXX)
find_package(Threads REQUIRED)
if(POSEMOTION_WITH_PCL)
  find_package(MPI COMPONENTS C)
  find_package(PCL 1.10 QUIET COMPONENTS common io)
  if(NOT PCL_FOUND)
    message(WARNING "PCL not found: PCD reading is disabled")
    set(POSEMOTION_WITH_PCL OFF)
  endif()
endif()

add_subdirectory(cpp)

if(POSEMOTION_BUILD_PYTHON)
  add_subdirectory(python/bindings)
endif()

if(POSEMOTION_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(POSEMOTION_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(POSEMOTION_BUILD_BENCHMARKS)
  add_subdirectory(tests/benchmarks)
endif()
