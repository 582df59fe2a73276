# libFuzzer targets of the readers (clang only): configure with
#   CC=clang CXX=clang++ cmake -S . -B build/fuzz -DPOSEMOTION_FUZZ=ON
# which builds the library with -fsanitize=fuzzer-no-link,address,undefined (top-level
# CMakeLists.txt); scripts/fuzz.sh builds and runs them over the corpus in tests/fuzz/corpus.
set(POSEMOTION_FUZZ_TARGETS ply obj pcd detector image)
set(fuzz_libs_ply posemotion_io)
set(fuzz_libs_obj posemotion_io)
set(fuzz_libs_pcd posemotion_io)
set(fuzz_libs_detector posemotion_linemod)
set(fuzz_libs_image posemotion_io)
foreach(name IN LISTS POSEMOTION_FUZZ_TARGETS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${fuzz_libs_${name}})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
