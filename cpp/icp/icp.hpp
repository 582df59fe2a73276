#pragma once
// Iterative closest point refinement of a rigid transform T_target_source (maps source
// points into the target frame: x_target = R x_source + t).
//
// Objectives (selected by IcpMethod), each minimised over correspondences (p_i, q_i)
// with p_i = T p_source_i:
//   point-to-point  sum w ||p - q||^2, solved in closed form (Horn / Umeyama: SVD of
//                   the weighted cross-covariance) per iteration;
//   point-to-plane  sum w (n_q . (p - q))^2 (Chen & Medioni 1991), linearised for a
//                   small twist and solved as 6x6 Gauss-Newton normal equations;
//   symmetric       sum w ((p - q) . (n_p + n_q))^2 with half the rotation applied to
//                   each side (Rusinkiewicz, SIGGRAPH 2019), wider basin;
//   generalized     sum w e^T (C_q + R C_p R^T)^-1 e, e = p - q, with plane-regularised
//   (gicp)          per-point covariances (Segal, Haehnel, Thrun, RSS 2009: plane-to-plane),
//                   Gauss-Newton with the information held fixed per iteration
//                   (covariance.hpp, gicp_terms.hpp).
// Gauss-Newton updates are applied through the exact SE(3) exponential, so the rotation
// block stays orthonormal. Robust kernels (Huber, Tukey, Cauchy) enter by iteratively
// reweighted least squares with weights w(r) at the stated scale.
// Correspondences: nearest target point within max_distance (KD-tree), or projective
// association into an organized depth image (icp_projective), optionally rejected when
// source and target normals differ by more than max_normal_angle.
//
// Honest convergence: `converged` is true only when an update's rotation fell below
// rotation_tolerance (rad) AND its translation below translation_tolerance (m).
// Every other stop sets converged = false and names the reason; one of them: the pose
// came back within the tolerances to where it was two updates earlier (a period-2 cycle
// of correspondence sets, which would otherwise run to max_iterations).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "icp/covariance.hpp"
#include "icp/point_types.hpp"

namespace posemotion::icp {

enum class IcpMethod { kPointToPoint, kPointToPlane, kSymmetric, kGicp };
enum class RobustKernel { kNone, kHuber, kTukey, kCauchy };

struct IcpOptions {
  IcpMethod method = IcpMethod::kPointToPlane;
  int max_iterations = 50;
  double max_distance = 0.02;                        // correspondence cut (m)
  double max_normal_angle = 3.14159265358979323846;  // rad; < pi needs normals on both sides
  double rotation_tolerance = 1e-6;                  // rad, of one update
  double translation_tolerance = 1e-6;               // m, of one update
  RobustKernel kernel = RobustKernel::kNone;
  double kernel_scale = 0.01;  // m, residual scale of the robust kernel
  int min_correspondences = 10;
  int num_threads = 0;               // <= 0: all OpenMP threads; results do not depend on it
  int normal_neighbours = 20;        // k for normals estimated when none are given
  int covariance_neighbours = 20;    // gicp: k for covariances estimated when none are given
  double covariance_epsilon = 1e-3;  // gicp: plane regularisation (epsilon, 1, 1), in (0, 1]
};

struct IcpResult {
  Eigen::Matrix4d T_target_source = Eigen::Matrix4d::Identity();
  bool converged = false;
  int iterations = 0;           // updates applied
  double rmse = 0.0;            // m, sqrt(mean ||T p - q||^2) over inliers at the returned T
  double fitness = 0.0;         // inliers / source points at the returned T
  int num_correspondences = 0;  // inliers at the returned T
  std::string reason;           // why it stopped
};

// Checks the options; throws std::invalid_argument naming the bad field.
void validate_options(const IcpOptions& options);

// Nearest-neighbour ICP. Normals are optional: point-to-plane estimates target normals
// (and symmetric both sides') by PCA over options.normal_neighbours when they are null.
// gicp uses the given covariances as they are (one symmetric positive definite 3x3 per
// point, e.g. from estimate_covariances_knn) or estimates them from
// options.covariance_neighbours neighbours with options.covariance_epsilon.
IcpResult icp(const Points& source, const Points& target, const Eigen::Matrix4d& T_init, const IcpOptions& options,
              const Points* source_normals = nullptr, const Points* target_normals = nullptr,
              const Covariances* source_covariances = nullptr, const Covariances* target_covariances = nullptr);

// Projective ICP against an organized target: a depth image (CV_16U * depth_scale or
// CV_32F metres) seen through K. The target frame is the camera frame, so the result is
// T_cam_source. Each transformed source point is projected into the image and matched
// to the closest valid pixel point in the (2 window + 1)^2 neighbourhood of its pixel.
// Target normals come from the depth image (cross products, estimate_normals_organized).
// The gicp method is not offered here (it needs target covariances): std::invalid_argument.
// The part of a width x height depth image that projective ICP of `source` from T_init
// reads: the source's projected box with a margin for the motion and the window (the whole
// image when a point is behind the camera or the box misses the image).
cv::Rect projective_region(const Points& source, const Eigen::Matrix3d& K, const Eigen::Matrix4d& T_init, int width,
                           int height, int window);

IcpResult icp_projective(const Points& source, const cv::Mat& depth, const Eigen::Matrix3d& K, double depth_scale,
                         const Eigen::Matrix4d& T_init, const IcpOptions& options, int window = 1,
                         const Points* source_normals = nullptr);

// Projective ICP in passes with shrinking (or any) correspondence gates: pass i runs
// `options` with max_distance x passes[i] from the previous pass's result (the first from
// T_init), as successive icp_projective calls would, except that the depth region is taken
// once at T_init and back-projected once, and target normals are estimated once per
// distinct depth jump. The result is the last pass's, with `iterations` summed over the
// passes. A pass that fails (too few correspondences) throws as icp_projective does.
// Throws std::invalid_argument for no passes or a fraction that is not positive and finite.
IcpResult icp_projective_passes(const Points& source, const cv::Mat& depth, const Eigen::Matrix3d& K,
                                double depth_scale, const Eigen::Matrix4d& T_init, const IcpOptions& options,
                                const std::vector<double>& passes, int window = 1,
                                const Points* source_normals = nullptr);

}  // namespace posemotion::icp
