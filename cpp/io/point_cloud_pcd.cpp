// PCD point-set reader through PCL's io (all of PCL's encodings).
#include <stdexcept>

#include "io/file_bytes.hpp"
#include "io/pcd_header.hpp"
#include "io/point_cloud.hpp"

#ifdef POSEMOTION_WITH_PCL
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#endif

namespace posemotion::io {
#ifdef POSEMOTION_WITH_PCL
namespace {
// The fields of PointT in blob (pcl::fromPCLPointCloud2), one row of `out` per point.
template <typename PointT, typename Matrix, typename Row>
void copy_rows(const pcl::PCLPointCloud2& blob, Matrix& out, Row row) {
  pcl::PointCloud<PointT> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  out.resize(static_cast<Eigen::Index>(cloud.size()), 3);
  for (size_t i = 0; i < cloud.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = row(cloud[i]);
}
}  // namespace
#endif

PointCloudData read_pcd_points(const std::string& path) {
  // Our own check first: PCL's reader crashes on files whose header and data disagree.
  check_pcd(read_file_bytes(path), path);
#ifndef POSEMOTION_WITH_PCL
  throw std::invalid_argument(path + ": PCD reading needs PCL, which this build lacks");
#else
  // PCL reports on stderr (a missing curvature field, a defaulted HEIGHT); every problem that
  // matters is an exception here, so its console stays quiet.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  int status = -1;
  try {
    status = reader.read(path, blob);
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": corrupt PCD file (" + e.what() + ")");
  }
  if (status < 0) throw std::invalid_argument(path + ": corrupt or unreadable PCD file");
  if (static_cast<size_t>(blob.width) * blob.height == 0 || blob.data.empty())
    throw std::invalid_argument(path + ": PCD file holds no points (corrupt or incomplete header?)");
  auto has = [&](const char* name) {
    for (const auto& f : blob.fields)
      if (f.name == name) return true;
    return false;
  };
  if (!has("x") || !has("y") || !has("z")) throw std::invalid_argument(path + ": PCD file lacks x, y or z fields");
  PointCloudData out;
  // x, y, z always; normals and colours when the file has those fields.
  copy_rows<pcl::PointXYZ>(blob, out.points, [](const pcl::PointXYZ& p) { return Eigen::RowVector3d(p.x, p.y, p.z); });
  if (has("normal_x") && has("normal_y") && has("normal_z")) {
    copy_rows<pcl::Normal>(blob, out.normals,
                           [](const pcl::Normal& q) { return Eigen::RowVector3d(q.normal_x, q.normal_y, q.normal_z); });
  }
  if (has("rgb") || has("rgba")) {
    copy_rows<pcl::PointXYZRGB>(blob, out.colors,
                                [](const pcl::PointXYZRGB& c) { return Eigen::Matrix<uint8_t, 1, 3>(c.r, c.g, c.b); });
  }
  out.width = static_cast<int>(blob.width);
  out.height = static_cast<int>(blob.height);
  out.organized = blob.height > 1;
  return out;
#endif
}

}  // namespace posemotion::io
