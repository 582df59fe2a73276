// libFuzzer target: LINEMOD detector files from memory (linemod::Detector::deserialize). The
// checksum is recomputed over the mutated payload so that the fuzzer reaches the parser behind
// it (a plain mutation would almost always stop at the checksum).
#include <cstring>
#include <vector>

#include "fuzz_common.hpp"
#include "io/file_bytes.hpp"
#include "linemod/detector.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> bytes(data, data + size);
  constexpr std::size_t kHeader = 24;              // magic, version, payload length, crc
  if (bytes.size() >= kHeader && size % 2 == 0) {  // half the inputs: a consistent checksum
    const std::uint64_t payload = bytes.size() - kHeader;
    std::memcpy(bytes.data() + 12, &payload, 8);
    const std::uint32_t crc = posemotion::io::crc32(bytes.data() + kHeader, payload);
    std::memcpy(bytes.data() + 20, &crc, 4);
    std::memcpy(bytes.data(), "PMLINEMD", 8);
  }
  return posemotion::fuzz::run_reader(bytes.data(), bytes.size(), [](const std::string& b) {
    const auto det = posemotion::linemod::Detector::deserialize(reinterpret_cast<const std::uint8_t*>(b.data()),
                                                                b.size(), "fuzz.pmd");
    // what loads must save to as many bytes (flags may be normalised, nothing lost or added)
    if (det.serialize().size() != b.size()) std::abort();
  });
}
