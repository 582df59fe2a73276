// libFuzzer target: Wavefront OBJ meshes from memory (io::parse_obj).
#include "fuzz_common.hpp"
#include "io/mesh.hpp"
#include "io/obj.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return posemotion::fuzz::run_reader(data, size, [](const std::string& bytes) {
    posemotion::io::Mesh mesh = posemotion::io::parse_obj(bytes, "fuzz.obj");
    posemotion::fuzz::require_valid(mesh);
  });
}
