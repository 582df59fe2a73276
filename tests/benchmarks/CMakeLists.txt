# C++ benchmarks (POSEMOTION_BUILD_BENCHMARKS=ON): compare against the reference libraries in
# the same run. They need OpenCV contrib (cv::linemod); the library itself never does.

# Motion planning: fast screw search against the reference nested golden search.
add_executable(bench_motion_plan bench_motion_plan.cpp)
target_link_libraries(bench_motion_plan PRIVATE posemotion_motion)

find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs rgbd)
if(OpenCV_rgbd_FOUND OR TARGET opencv_rgbd)
  add_executable(bench_linemod bench_linemod.cpp)
  target_link_libraries(bench_linemod PRIVATE posemotion_linemod opencv_rgbd)
  target_compile_definitions(bench_linemod PRIVATE POSEMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
else()
  message(WARNING "opencv_rgbd not found: bench_linemod is not built")
endif()

# ICP reference: PCL's registration on the inputs of tests/benchmarks/bench_icp*.py.
add_subdirectory(bench_icp_pcl)

# Rasterizer speed without Python (profiling with perf; bench_render.py has the full table).
add_executable(bench_render_cpp bench_render.cpp)
target_link_libraries(bench_render_cpp PRIVATE posemotion_render)
target_compile_definitions(bench_render_cpp PRIVATE POSEMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Training: render vs feature-extraction time per view, train_views on 1 and 2 threads.
add_executable(bench_training_cpp bench_training.cpp)
target_link_libraries(bench_training_cpp PRIVATE posemotion_training)
target_compile_definitions(bench_training_cpp PRIVATE POSEMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
