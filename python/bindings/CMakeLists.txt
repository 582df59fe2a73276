# The one binding layer: posemotion._core, installed inside the Python package.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
# pybind11: Debian's (pybind11-dev) when it is 2.12 or newer, the first version that reads
# NumPy 2 arrays (Debian 13 ships 2.13); otherwise the one of the build requirements in
# pyproject.toml, which scikit-build-core puts on CMAKE_PREFIX_PATH (Debian 12 ships 2.10).
find_package(pybind11 2.12 CONFIG QUIET PATHS /usr/lib/cmake/pybind11 /usr/share/cmake/pybind11 NO_DEFAULT_PATH)
if(NOT pybind11_FOUND)
  unset(pybind11_DIR CACHE)
  find_package(pybind11 2.12 CONFIG REQUIRED)
endif()
message(STATUS "pybind11 ${pybind11_VERSION} from ${pybind11_DIR}")
file(GLOB binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core MODULE ${binding_sources})
target_link_libraries(_core PRIVATE posemotion_core)
target_compile_definitions(_core PRIVATE POSEMOTION_VERSION_STRING="${PROJECT_VERSION}")
install(TARGETS _core LIBRARY DESTINATION posemotion)
