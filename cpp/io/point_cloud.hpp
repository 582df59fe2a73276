#pragma once
// Reading point sets from files: PCD and PLY vertex elements.
//
// A point set is what ICP consumes: xyz (metres, as stored in the file), and normals
// and colours when the file has them. Faces, range grids and other elements are
// skipped. Corrupt or unsupported files throw std::invalid_argument naming the file.
#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace posemotion::io {

struct PointCloudData {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> points;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> normals;  // 0 rows when absent
  Eigen::Matrix<uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor> colors;  // RGB, 0 rows when absent
  bool organized = false;                                             // PCD with height > 1 (rows are v * width + u)
  int width = 0, height = 0;
};

// Dispatches on the extension (.pcd, .ply; case-insensitive).
PointCloudData read_point_cloud(const std::string& path);

// PLY: the vertex element as read by io::read_ply (ascii or binary, optional normals and
// colours; faces and other elements are ignored here). Tolerates CRLF line ends.
PointCloudData read_ply_points(const std::string& path);

// PCD (any PCL encoding: ascii, binary, binary_compressed): fields x y z, optionally
// normal_x normal_y normal_z and rgb / rgba (packed 0x00RRGGBB).
PointCloudData read_pcd_points(const std::string& path);

}  // namespace posemotion::io
