// Runs PCL's IterativeClosestPointWithNormals (point-to-plane) or IterativeClosestPoint
// (point-to-point) for each initial pose and prints the result and the time.
//
// Usage: bench_icp_pcl SOURCE.bin TARGET.bin POSES.bin METHOD MAX_ITER MAX_DIST EPS
//   *.bin clouds: int64 N, then N rows of 6 float64 (x y z nx ny nz);
//   POSES.bin: int64 M, then M row-major 4x4 float64 T_target_source initial guesses;
//   METHOD: point_to_plane | point_to_point | symmetric; EPS: transformation epsilon
//   (0: run all MAX_ITER iterations).
// Output, one line per pose: 16 numbers of T_target_source (row-major), milliseconds,
// converged (0/1).
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {
using Cloud = pcl::PointCloud<pcl::PointNormal>;

Cloud::Ptr read_cloud(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  int64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  std::vector<double> v(static_cast<size_t>(n) * 6);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
  if (!in) throw std::runtime_error("cannot read " + path);
  Cloud::Ptr c(new Cloud);
  c->resize(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    auto& p = (*c)[static_cast<size_t>(i)];
    p.x = static_cast<float>(v[6 * i]);
    p.y = static_cast<float>(v[6 * i + 1]);
    p.z = static_cast<float>(v[6 * i + 2]);
    p.normal_x = static_cast<float>(v[6 * i + 3]);
    p.normal_y = static_cast<float>(v[6 * i + 4]);
    p.normal_z = static_cast<float>(v[6 * i + 5]);
  }
  return c;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 8) {
    std::cerr << "usage: bench_icp_pcl SOURCE.bin TARGET.bin POSES.bin METHOD MAX_ITER MAX_DIST EPS\n";
    return 2;
  }
  const Cloud::Ptr source = read_cloud(argv[1]);
  const Cloud::Ptr target = read_cloud(argv[2]);
  std::ifstream in(argv[3], std::ios::binary);
  int64_t m = 0;
  in.read(reinterpret_cast<char*>(&m), sizeof m);
  const std::string method = argv[4];
  const int max_iter = std::stoi(argv[5]);
  const double max_dist = std::stod(argv[6]);
  const double eps = std::stod(argv[7]);
  for (int64_t k = 0; k < m; ++k) {
    double T[16];
    in.read(reinterpret_cast<char*>(T), sizeof T);
    Eigen::Matrix4f guess;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) guess(r, c) = static_cast<float>(T[4 * r + c]);
    std::unique_ptr<pcl::IterativeClosestPoint<pcl::PointNormal, pcl::PointNormal>> icp;
    if (method == "point_to_point") {
      icp.reset(new pcl::IterativeClosestPoint<pcl::PointNormal, pcl::PointNormal>);
    } else {
      auto* n = new pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>;
      n->setUseSymmetricObjective(method == "symmetric");
      icp.reset(n);
    }
    Cloud aligned;
    const auto t0 = std::chrono::steady_clock::now();
    icp->setInputSource(source);
    icp->setInputTarget(target);
    icp->setMaximumIterations(max_iter);
    icp->setMaxCorrespondenceDistance(max_dist);
    icp->setTransformationEpsilon(eps);
    icp->setTransformationRotationEpsilon(eps > 0 ? 1.0 - eps : 1.0);
    icp->setEuclideanFitnessEpsilon(eps > 0 ? eps : -1.0);
    icp->align(aligned, guess);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const Eigen::Matrix4f R = icp->getFinalTransformation();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) std::printf("%.9g ", static_cast<double>(R(r, c)));
    std::printf("%.4f %d\n", ms, icp->hasConverged() ? 1 : 0);
  }
  return 0;
}
