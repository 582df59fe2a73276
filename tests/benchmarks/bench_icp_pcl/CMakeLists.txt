# bench_icp_pcl: PCL's ICP on the inputs written by tests/benchmarks/bench_icp.py, as the
# reference for the ICP benchmark and basin study. Standalone (the Python script
# configures it into build/bench_icp_pcl) or via add_subdirectory when
# POSEMOTION_BUILD_BENCHMARKS=ON. PCL registration is linked here only.
cmake_minimum_required(VERSION 3.18)
project(bench_icp_pcl LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(MPI COMPONENTS C)  # Debian's VTK config (pulled in by PCL) needs MPI::MPI_C
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search registration)
add_executable(bench_icp_pcl bench_icp_pcl.cpp)
target_include_directories(bench_icp_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(bench_icp_pcl PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(bench_icp_pcl PRIVATE ${PCL_LIBRARIES})
