#include "icp/plane_fit.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

#ifdef POSEMOTION_WITH_PCL
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#endif

namespace posemotion::icp {
namespace {

std::vector<uint8_t> within(const Points& P, const Eigen::Vector3d& n, double d, double threshold,
                            Eigen::Index* count) {
  std::vector<uint8_t> in(static_cast<size_t>(P.rows()));
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    in[static_cast<size_t>(i)] = std::abs(P.row(i).dot(n) + d) <= threshold;
    k += in[static_cast<size_t>(i)];
  }
  *count = k;
  return in;
}

}  // namespace

std::optional<PlaneFit> fit_plane(const Points& points, double threshold, int iterations) {
  require_finite(points, "points");
  if (!(std::isfinite(threshold) && threshold > 0.0))
    throw std::invalid_argument("threshold: must be a positive finite distance in metres");
  if (iterations < 1) throw std::invalid_argument("iterations: must be at least 1, got " + std::to_string(iterations));
  if (points.rows() < 3) return std::nullopt;
#ifndef POSEMOTION_WITH_PCL
  throw std::runtime_error("fit_plane: posemotion was built without PCL (POSEMOTION_WITH_PCL=OFF)");
#else
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(static_cast<size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    (*cloud)[static_cast<size_t>(i)] = pcl::PointXYZ(static_cast<float>(points(i, 0)), static_cast<float>(points(i, 1)),
                                                     static_cast<float>(points(i, 2)));
  }
  // random = false: the model's sampler and RANSAC use PCL's fixed seed, so the fit is repeatable.
  pcl::SampleConsensusModelPlane<pcl::PointXYZ>::Ptr model(
      new pcl::SampleConsensusModelPlane<pcl::PointXYZ>(cloud, /*random=*/false));
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, threshold);  // SampleConsensus(random = false)
  ransac.setMaxIterations(iterations);
  if (!ransac.computeModel()) return std::nullopt;
  Eigen::VectorXf coefficients;
  ransac.getModelCoefficients(coefficients);
  if (coefficients.size() != 4) return std::nullopt;
  Eigen::Vector3d n = coefficients.head<3>().cast<double>();
  const double len = n.norm();
  if (!(len > 0.0) || !std::isfinite(len)) return std::nullopt;
  n /= len;
  double d = static_cast<double>(coefficients[3]) / len;

  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Index count = 0;
    const std::vector<uint8_t> in = within(points, n, d, threshold, &count);
    if (count < 3) return std::nullopt;
    Eigen::Matrix<double, Eigen::Dynamic, 3> A(count, 3);
    for (Eigen::Index i = 0, k = 0; i < points.rows(); ++i)
      if (in[static_cast<size_t>(i)]) A.row(k++) = points.row(i);
    const Eigen::RowVector3d c = A.colwise().mean();
    A.rowwise() -= c;
    const Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, 3> > svd(A, Eigen::ComputeFullV);
    n = svd.matrixV().col(2);
    d = -c.dot(n);
  }
  if (n.z() > 0.0) {
    n = -n;
    d = -d;
  }
  PlaneFit fit;
  fit.normal = n;
  fit.d = d;
  Eigen::Index count = 0;
  fit.inliers = within(points, n, d, threshold, &count);
  return fit;
#endif
}

}  // namespace posemotion::icp
