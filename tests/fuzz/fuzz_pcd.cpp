// libFuzzer target: PCD point clouds. Our header check runs on the bytes; whatever it accepts
// is handed to PCL's reader (through a file, the only way PCL reads), which must then not crash.
#include <unistd.h>

#include <fstream>

#include "fuzz_common.hpp"
#include "io/pcd_header.hpp"
#include "io/point_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/posemotion-fuzz-" + std::to_string(::getpid()) + ".pcd";
  return posemotion::fuzz::run_reader(data, size, [](const std::string& bytes) {
    posemotion::io::check_pcd(bytes, "fuzz.pcd", 1 << 16);
    {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    const posemotion::io::PointCloudData cloud = posemotion::io::read_pcd_points(path);
    if (cloud.points.rows() == 0) std::abort();  // accepted means points
  });
}
