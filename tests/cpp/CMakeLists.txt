# One GoogleTest executable per component: tests/cpp/<component>/*.cpp -> test_<component>.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB component_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS component_dirs)
  if(IS_DIRECTORY ${dir})
    get_filename_component(component ${dir} NAME)
    file(GLOB test_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(test_sources)
      add_executable(test_${component} ${test_sources})
      if(TARGET posemotion_${component})
        set(lib posemotion_${component})
      else()
        set(lib posemotion_core)  # cross-component suites (tests/cpp/integration, ...)
      endif()
      target_link_libraries(test_${component} PRIVATE ${lib} GTest::gtest GTest::gtest_main)
      target_compile_definitions(test_${component} PRIVATE
        POSEMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        POSEMOTION_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
      gtest_discover_tests(test_${component} DISCOVERY_TIMEOUT 60
        PROPERTIES ENVIRONMENT "POSEMOTION_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
    endif()
  endif()
endforeach()

# The linemod parity tests compare against OpenCV contrib's cv::linemod (module rgbd), which
# only the tests use; the library itself never depends on contrib.
if(TARGET test_linemod)
  find_package(OpenCV QUIET COMPONENTS rgbd)
  if(OpenCV_rgbd_FOUND OR TARGET opencv_rgbd)
    target_link_libraries(test_linemod PRIVATE opencv_rgbd)
    target_compile_definitions(test_linemod PRIVATE POSEMOTION_HAVE_CV_LINEMOD=1)
  else()
    message(WARNING "opencv_rgbd (libopencv-contrib-dev) not found: linemod parity tests are skipped")
  endif()
endif()
