// PCD point-set reader through PCL's io (all of PCL's encodings).
#include <stdexcept>

#include "io/point_cloud.hpp"

#ifdef POSEMOTION_WITH_PCL
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#endif

#include <fstream>

namespace posemotion::io {

PointCloudData read_pcd_points(const std::string& path) {
  if (!std::ifstream(path).good()) throw std::invalid_argument(path + ": cannot open file");
#ifndef POSEMOTION_WITH_PCL
  throw std::invalid_argument(path + ": PCD reading needs PCL, which this build lacks");
#else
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
    for (const auto& f : blob.fields) if (f.name == name) return true;
    return false;
  };
  if (!has("x") || !has("y") || !has("z"))
    throw std::invalid_argument(path + ": PCD file lacks x, y or z fields");
  PointCloudData out;
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::fromPCLPointCloud2(blob, xyz);
  const auto n = static_cast<Eigen::Index>(xyz.size());
  out.points.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& p = xyz[static_cast<size_t>(i)];
    out.points.row(i) << p.x, p.y, p.z;
  }
  if (has("normal_x") && has("normal_y") && has("normal_z")) {
    pcl::PointCloud<pcl::Normal> nrm;
    pcl::fromPCLPointCloud2(blob, nrm);
    out.normals.resize(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& q = nrm[static_cast<size_t>(i)];
      out.normals.row(i) << q.normal_x, q.normal_y, q.normal_z;
    }
  }
  if (has("rgb") || has("rgba")) {
    pcl::PointCloud<pcl::PointXYZRGB> col;
    pcl::fromPCLPointCloud2(blob, col);
    out.colors.resize(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& c = col[static_cast<size_t>(i)];
      out.colors.row(i) << c.r, c.g, c.b;
    }
  }
  out.width = static_cast<int>(blob.width);
  out.height = static_cast<int>(blob.height);
  out.organized = blob.height > 1;
  return out;
#endif
}

}  // namespace posemotion::io
