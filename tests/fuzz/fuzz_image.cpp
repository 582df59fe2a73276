// libFuzzer target: the PNG/JPEG structure checks that run before OpenCV decodes a file.
#include "fuzz_common.hpp"
#include "io/image_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return posemotion::fuzz::run_reader(
      data, size, [](const std::string& bytes) { posemotion::io::check_encoded_image(bytes, "fuzz.png"); });
}
