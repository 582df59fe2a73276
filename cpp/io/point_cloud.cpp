// Point sets from files: PLY through the mesh reader (faces and other elements such as the
// Stanford scans' range grids are read or skipped there), PCD through PCL
// (point_cloud_pcd.cpp), dispatched by extension.
#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "io/ply.hpp"
#include "io/point_cloud.hpp"

namespace posemotion::io {

PointCloudData read_ply_points(const std::string& path) {
  Mesh mesh = read_ply(path);
  PointCloudData out;
  out.points = mesh.vertices;
  out.normals = std::move(mesh.normals);
  out.colors = std::move(mesh.colors);
  out.width = static_cast<int>(out.points.rows());
  out.height = 1;
  return out;
}

PointCloudData read_point_cloud(const std::string& path) {
  std::string ext;
  const auto dot = path.find_last_of('.');
  if (dot != std::string::npos) ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "ply") return read_ply_points(path);
  if (ext == "pcd") return read_pcd_points(path);
  throw std::invalid_argument(path + ": unsupported point-cloud extension (expected .pcd or .ply)");
}

}  // namespace posemotion::io
