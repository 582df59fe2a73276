# One static library, posemotion_core, made of one folder per component.
# Each component folder lists its sources in its own sources.cmake, so work on one
# component never touches another's build file.
set(POSEMOTION_COMPONENTS geometry motion linemod render icp pose io)
set(POSEMOTION_CORE_SOURCES "")
foreach(component IN LISTS POSEMOTION_COMPONENTS)
  set(COMPONENT_SOURCES "")
  include(${CMAKE_CURRENT_SOURCE_DIR}/${component}/sources.cmake)
  foreach(src IN LISTS COMPONENT_SOURCES)
    list(APPEND POSEMOTION_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${component}/${src})
  endforeach()
endforeach()

add_library(posemotion_core STATIC ${POSEMOTION_CORE_SOURCES})
target_include_directories(posemotion_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(posemotion_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS} Threads::Threads)
target_include_directories(posemotion_core PUBLIC ${OpenCV_INCLUDE_DIRS})
if(OpenMP_CXX_FOUND)
  target_link_libraries(posemotion_core PUBLIC OpenMP::OpenMP_CXX)
endif()
target_compile_options(posemotion_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_compile_definitions(posemotion_core PUBLIC POSEMOTION_VERSION="${PROJECT_VERSION}")
if(POSEMOTION_WITH_PCL)
  # PCL is confined to the translation units that read PCD files (io/pcd_*.cpp).
  target_include_directories(posemotion_core PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(posemotion_core PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES})
  target_compile_definitions(posemotion_core PUBLIC POSEMOTION_WITH_PCL=1)
endif()
