#pragma once
// Point-set helpers for ICP: back-projection of a depth image, surface normals
// (PCA over nearest neighbours, or cross products on an organized cloud) and voxel
// downsampling. All distances in metres; K is the 3x3 pinhole matrix
// [fx 0 cx; 0 fy cy; 0 0 1] of the depth camera.
#include <Eigen/Core>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "icp/point_types.hpp"

namespace posemotion::icp {

// Back-projects depth (CV_16U scaled by depth_scale to metres, or CV_32F already in
// metres, depth_scale ignored) through K: x = (u - cx) z / fx, y = (v - cy) z / fy.
// Invalid depth (0 or NaN/inf) is dropped; with organized = true every pixel gives a
// row (row index v * W + u) and invalid ones are NaN.
Points depth_to_points(const cv::Mat& depth, const Eigen::Matrix3d& K, double depth_scale, bool organized);

// Centred scatter matrix sum_j (p_j - mean)(p_j - mean)^T of the rows `idx` of points
// (two passes: the mean first, so no cancellation). The PCA behind both the k-NN normals and
// the GICP covariances.
Eigen::Matrix3d centred_scatter(const Points& points, const std::vector<Eigen::Index>& idx);

class KdTree;
// fn(i, centred scatter of the k nearest neighbours of point i) for every point, the points
// split over num_threads threads (OpenMP, 0 = all); `tree` is built over `points`. The loop
// shared by the k-NN normals and the GICP covariances.
void for_each_neighbourhood_scatter(const Points& points, const KdTree& tree, int k, int num_threads,
                                    const std::function<void(Eigen::Index, const Eigen::Matrix3d&)>& fn);

// Unit normals by PCA of the k nearest neighbours of every point (the eigenvector of
// the smallest covariance eigenvalue), flipped to face `viewpoint`.
Points estimate_normals_knn(const Points& points, int k, const Eigen::Vector3d& viewpoint, int num_threads = 0);

// Normals of an organized cloud (rows v * width + u, NaN rows invalid) from the cross
// product of central differences (u+1 - u-1) x (v+1 - v-1), facing `viewpoint`;
// NaN where a neighbour is invalid or the neighbours jump by more than
// max_depth_jump (metres, a depth discontinuity, not a surface).
Points estimate_normals_organized(const Points& organized, int height, int width, const Eigen::Vector3d& viewpoint,
                                  double max_depth_jump);

// Mean of the points in each occupied voxel of edge voxel_size (> 0), in order of the
// voxels' first point. When normals has as many rows as points, *out_normals gets the
// renormalized mean normal per voxel.
Points voxel_downsample(const Points& points, double voxel_size, const Points* normals = nullptr,
                        Points* out_normals = nullptr);

}  // namespace posemotion::icp
