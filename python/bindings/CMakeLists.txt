# The one binding layer: posemotion._core, installed inside the Python package.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
# pybind11 from Debian (pybind11-dev), as the design card asks.
find_package(pybind11 2.10 CONFIG REQUIRED HINTS /usr/lib/cmake/pybind11 /usr/share/cmake/pybind11)
file(GLOB binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core MODULE ${binding_sources})
target_link_libraries(_core PRIVATE posemotion_core)
target_compile_definitions(_core PRIVATE POSEMOTION_VERSION_STRING="${PROJECT_VERSION}")
install(TARGETS _core LIBRARY DESTINATION posemotion)
