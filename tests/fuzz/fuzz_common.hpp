#pragma once
// Shared by the libFuzzer targets: every reader must either accept the bytes or throw
// std::invalid_argument; any other exception, a crash or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace posemotion::fuzz {

template <typename Parse>
int run_reader(const std::uint8_t* data, std::size_t size, Parse parse) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    parse(bytes);
  } catch (const std::invalid_argument&) {
    // the documented outcome for bad input
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reader threw something other than std::invalid_argument: %s\n", e.what());
    std::abort();
  }
  return 0;
}

// What a mesh parser returns must pass validate_mesh: a parser that accepts bytes and returns
// an invalid mesh is a finding too.
template <typename Mesh>
void require_valid(Mesh& mesh) {
  try {
    validate_mesh(mesh);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parser returned an invalid mesh: %s\n", e.what());
    std::abort();
  }
}

}  // namespace posemotion::fuzz
