// Over 400 lines on purpose: the ICP loop of every method (point-to-point, point-to-plane,
// symmetric, GICP, projective) shares its correspondence step, normal equations and stopping
// tests, which would otherwise need an internal header of their own.
#include "icp/icp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "geometry/camera.hpp"
#include "geometry/rigid.hpp"
#include "icp/gicp_terms.hpp"
#include "icp/kdtree.hpp"
#include "icp/point_ops.hpp"
#include "icp/threads.hpp"

namespace posemotion::icp {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
constexpr double kPi = 3.14159265358979323846;

// Points are processed in chunks of this fixed size; each chunk's partial sums are
// added in chunk order, so the result is bit-identical for any thread count.
constexpr Eigen::Index kChunk = 256;
// Below this many source points a pass runs on one thread. A pass over a thousand points
// takes tens of microseconds, less than waking a second thread; and when the other core is
// busy, each of the ~50 fork/joins of a call waits for a time slice: a projective ICP of
// 1000 model points measured 100 ms per call on two threads beside another process, 2 ms
// on one.
constexpr Eigen::Index kParallelMinPoints = 16384;

// Partial sums of one chunk: normal equations (point-to-plane, symmetric, gicp) or weighted
// moments (point-to-point), and inlier statistics.
struct Partial {
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  double w = 0.0;
  Eigen::Vector3d sp = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  Eigen::Matrix3d spq = Eigen::Matrix3d::Zero();
  double sum_d2 = 0.0;
  long count = 0;
  void add(const Partial& o) {
    H += o.H;
    g += o.g;
    w += o.w;
    sp += o.sp;
    sq += o.sq;
    spq += o.spq;
    sum_d2 += o.sum_d2;
    count += o.count;
  }
};

double robust_weight(RobustKernel kernel, double r, double c) {
  const double a = std::abs(r);
  switch (kernel) {
    case RobustKernel::kNone: return 1.0;
    case RobustKernel::kHuber: return a <= c ? 1.0 : c / a;
    case RobustKernel::kCauchy: return 1.0 / (1.0 + (r / c) * (r / c));
    case RobustKernel::kTukey: {
      if (a >= c) return 0.0;
      const double u = 1.0 - (r / c) * (r / c);
      return u * u;
    }
  }
  return 1.0;
}

// Exact SE(3) exponential of the twist (w, v): rotation exp([w]x), translation V v with
// V = I + (1 - cos t)/t^2 [w]x + (t - sin t)/t^3 [w]x^2 (series near t = 0).
Eigen::Matrix4d se3_exp(const Eigen::Vector3d& w, const Eigen::Vector3d& v) {
  const double t = w.norm();
  const Eigen::Matrix3d W = geometry::skew(w);
  double a, b;
  Eigen::Matrix3d R;
  if (t < 1e-6) {
    a = 0.5 - t * t / 24.0;
    b = 1.0 / 6.0 - t * t / 120.0;
    R = Eigen::Matrix3d::Identity() + W + 0.5 * W * W;
    R = geometry::project_to_so3(R);
  } else {
    a = (1.0 - std::cos(t)) / (t * t);
    b = (t - std::sin(t)) / (t * t * t);
    R = Eigen::AngleAxisd(t, w / t).toRotationMatrix();
  }
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = (Eigen::Matrix3d::Identity() + a * W + b * W * W) * v;
  return T;
}

Eigen::Matrix4d rotation_about_origin(const Eigen::Vector3d& w) { return se3_exp(w, Eigen::Vector3d::Zero()); }

Eigen::Matrix4d translation(const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topRightCorner<3, 1>() = t;
  return T;
}

double rotation_angle(const Eigen::Matrix3d& R) { return geometry::rotation_angle(Eigen::Matrix3d::Identity(), R); }

// The target side of ICP: points, optional normals and an association rule
// associate(p, max_d2, &j, &d2) -> bool (j indexes target rows). With `reuse` (the
// KD-tree of target for exact nearest neighbours) searches are cached, see Cache.
// gicp needs both covariance sets (source_cov, target_cov, one per row); the other
// methods ignore them.
template <class Associate>
IcpResult run_icp(const Points& source, const Points* source_normals, const Points& target,
                  const Points* target_normals, Associate&& associate, const Eigen::Matrix4d& T_init,
                  const IcpOptions& o, const KdTree* reuse, const Covariances* source_cov = nullptr,
                  const Covariances* target_cov = nullptr) {
  IcpResult result;
  Eigen::Matrix4d T = geometry::validate_rigid(T_init, "T_init");
  const Eigen::Index n = source.rows();
  const Eigen::Index num_chunks = (n + kChunk - 1) / kChunk;
  const int threads = n >= kParallelMinPoints ? resolve_threads(o.num_threads) : 1;
  const bool use_angle = o.max_normal_angle < kPi;
  const double cos_max = std::cos(o.max_normal_angle);
  const double max_d2 = o.max_distance * o.max_distance;
  const Eigen::Vector3d c_source = source.colwise().mean().transpose();
  const bool gicp = o.method == IcpMethod::kGicp;
  if (gicp && !(source_cov && target_cov))
    throw std::logic_error("run_icp: gicp without covariances");  // icp() always supplies them
  const double info_scale = 2.0 * o.covariance_epsilon;           // residual in metres, gicp_terms.hpp
  std::vector<Partial> partials(static_cast<size_t>(num_chunks));
  // Exact reuse of nearest neighbours (the KD-tree path): a fresh search at the anchor
  // position a of a source point gives its nearest target point q at distance d1 and a
  // lower bound d2 on every other target point's distance. Once the point has moved by
  // delta = |p - a|, every other point is at least d2 - delta away and q at most
  // d1 + delta, so q is still the nearest while d1 + 2 delta < d2 (triangle
  // inequality): no search needed. Near convergence this skips almost all searches.
  struct Cache {
    Eigen::Vector3d anchor;
    double d1 = 0.0, d2 = -1.0;  // d2 < 0: nothing cached
    Eigen::Index j = -1;
  };
  std::vector<Cache> cache(reuse ? static_cast<size_t>(n) : 0);
  // One pass over the source: associate and accumulate at pose T around pivot c.
  auto pass = [&](const Eigen::Matrix4d& Tc, const Eigen::Vector3d& c, bool accumulate) {
    const Eigen::Matrix3d R = Tc.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = Tc.topRightCorner<3, 1>();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (Eigen::Index ch = 0; ch < num_chunks; ++ch) {
      Partial part;
      const Eigen::Index end = std::min(n, (ch + 1) * kChunk);
      for (Eigen::Index i = ch * kChunk; i < end; ++i) {
        const Eigen::Vector3d p = R * source.row(i).transpose() + t;
        Eigen::Index j = -1;
        double d2 = 0.0;
        if (reuse) {
          Cache& k = cache[static_cast<size_t>(i)];
          const double delta = k.d2 >= 0.0 ? (p - k.anchor).norm() : 0.0;
          if (k.d2 >= 0.0 && k.d1 + 2.0 * delta < k.d2) {
            j = k.j;
            d2 = (target.row(j).transpose() - p).squaredNorm();
            if (d2 > max_d2) continue;  // still the nearest, now beyond the cut
          } else {
            double first_sq, second_sq;
            j = reuse->nearest_two(p, max_d2, &first_sq, &second_sq);
            if (j < 0) {
              k.d2 = -1.0;
              continue;
            }
            k.anchor = p;
            k.d1 = std::sqrt(first_sq);
            k.d2 = std::sqrt(second_sq);
            k.j = j;
            d2 = first_sq;
          }
        } else if (!associate(p, max_d2, &j, &d2)) {
          continue;
        }
        const Eigen::Vector3d q = target.row(j).transpose();
        Eigen::Vector3d nq = Eigen::Vector3d::Zero(), np = Eigen::Vector3d::Zero();
        if (target_normals) {
          nq = target_normals->row(j).transpose();
          if (!nq.allFinite()) continue;
        }
        if (source_normals) {
          np = R * source_normals->row(i).transpose();
          if (!np.allFinite()) continue;
        }
        if (use_angle && np.dot(nq) < cos_max) continue;
        part.sum_d2 += d2;
        ++part.count;
        if (!accumulate) continue;
        const Eigen::Vector3d pc = p - c, qc = q - c;
        if (gicp) {
          const Eigen::Matrix3d& Cs = (*source_cov)[static_cast<size_t>(i)];
          const GicpTerm term =
              gicp_term(p, q, (*target_cov)[static_cast<size_t>(j)], R * Cs * R.transpose(), c, info_scale);
          gicp_accumulate(term, robust_weight(o.kernel, term.r, o.kernel_scale), part.H, part.g);
          continue;
        }
        if (o.method == IcpMethod::kPointToPoint) {
          const double w = robust_weight(o.kernel, std::sqrt(d2), o.kernel_scale);
          part.w += w;
          part.sp += w * pc;
          part.sq += w * qc;
          part.spq.noalias() += w * pc * qc.transpose();
          continue;
        }
        Eigen::Vector3d nrm = nq, lever = pc;
        if (o.method == IcpMethod::kSymmetric) {
          nrm = (np.dot(nq) < 0.0 ? -np : np) + nq;
          lever = pc + qc;
        }
        const double r = nrm.dot(p - q);
        const double w = robust_weight(o.kernel, r, o.kernel_scale);
        Vector6d J;
        J.head<3>() = lever.cross(nrm);
        J.tail<3>() = nrm;
        part.H.selfadjointView<Eigen::Upper>().rankUpdate(J, w);
        part.g.noalias() += (w * r) * J;
      }
      partials[static_cast<size_t>(ch)] = part;
    }
    Partial total;
    for (const Partial& part : partials) total.add(part);  // fixed order: deterministic
    return total;
  };

  // Each iteration depends on T alone (correspondences, pivot and weights all follow from
  // it), so a pose that comes back to where it was two updates earlier has entered a
  // period-2 cycle (some points alternate between two nearest neighbours) and would
  // repeat it until max_iterations. Measured on the bunny with gicp and a 2 cm cut:
  // alternating updates of 5e-6 rad, identical in small_gicp. We stop there, with
  // converged = false and the reason, instead of iterating on.
  Eigen::Matrix4d T_previous = T, T_before_previous = T;
  int iter = 0;
  for (; iter < o.max_iterations; ++iter) {
    const Eigen::Vector3d c = T.topLeftCorner<3, 3>() * c_source + T.topRightCorner<3, 1>();
    const Partial s = pass(T, c, true);
    if (s.count < o.min_correspondences) {
      result.reason =
          "too few correspondences (" + std::to_string(s.count) + " < " + std::to_string(o.min_correspondences) + ")";
      break;
    }
    Eigen::Matrix4d dT_c;  // update about the pivot c
    if (o.method == IcpMethod::kPointToPoint) {
      if (!(s.w > 0.0)) {
        result.reason = "all correspondence weights are zero (robust kernel scale too small?)";
        break;
      }
      const Eigen::Vector3d mp = s.sp / s.w, mq = s.sq / s.w;
      const Eigen::Matrix3d C = s.spq - s.w * mp * mq.transpose();
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
      if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
      const Eigen::Matrix3d Rd = svd.matrixV() * D * svd.matrixU().transpose();
      dT_c = Eigen::Matrix4d::Identity();
      dT_c.topLeftCorner<3, 3>() = Rd;
      dT_c.topRightCorner<3, 1>() = mq - Rd * mp;
    } else {
      const Matrix6d H = s.H.selfadjointView<Eigen::Upper>();
      Eigen::LDLT<Matrix6d> ldlt(H);
      const Vector6d x = ldlt.solve(-s.g);
      if (ldlt.info() != Eigen::Success || !x.allFinite() ||
          ldlt.vectorD().minCoeff() <= 1e-12 * std::max(1.0, H.diagonal().maxCoeff())) {
        result.reason = "degenerate geometry: the normal equations are singular";
        break;
      }
      if (o.method == IcpMethod::kSymmetric) {
        // q = R_a (R_a p + t): the rotation a is applied half on each side.
        const Eigen::Matrix4d Ra = rotation_about_origin(x.head<3>());
        dT_c = Ra * translation(x.tail<3>()) * Ra;
      } else {
        dT_c = se3_exp(x.head<3>(), x.tail<3>());
      }
    }
    const Eigen::Matrix4d dT = translation(c) * dT_c * translation(-c);
    T = dT * T;
    T.topLeftCorner<3, 3>() = geometry::project_to_so3(T.topLeftCorner<3, 3>());
    const double d_rot = rotation_angle(dT.topLeftCorner<3, 3>());
    const double d_trans = dT.topRightCorner<3, 1>().norm();
    if (d_rot < o.rotation_tolerance && d_trans < o.translation_tolerance) {
      result.converged = true;
      ++iter;
      result.reason = "converged: update below rotation_tolerance and translation_tolerance";
      break;
    }
    if (iter >= 1) {
      const Eigen::Matrix4d back = T_before_previous.inverse() * T;
      if (rotation_angle(back.topLeftCorner<3, 3>()) < o.rotation_tolerance &&
          back.topRightCorner<3, 1>().norm() < o.translation_tolerance) {
        ++iter;
        result.reason =
            "cycling: the pose returned within the tolerances to where it was two "
            "updates earlier (two correspondence sets alternate; last update " +
            std::to_string(d_rot) + " rad, " + std::to_string(d_trans) + " m)";
        break;
      }
    }
    T_before_previous = T_previous;
    T_previous = T;
  }
  result.iterations = iter;
  if (!result.converged && result.reason.empty()) result.reason = "max_iterations reached";

  // Report inlier statistics at the returned transform, not at the one before the last update.
  const Partial fin = pass(T, Eigen::Vector3d::Zero(), false);
  result.T_target_source = T;
  result.num_correspondences = static_cast<int>(fin.count);
  result.fitness = n > 0 ? static_cast<double>(fin.count) / static_cast<double>(n) : 0.0;
  result.rmse = fin.count > 0 ? std::sqrt(fin.sum_d2 / static_cast<double>(fin.count)) : 0.0;
  return result;
}

void require_cloud(const Points& points, const std::string& name) {
  if (points.rows() == 0) throw std::invalid_argument(name + ": empty point set");
  require_finite(points, name);
}

}  // namespace

void validate_options(const IcpOptions& o) {
  if (o.max_iterations < 0) throw std::invalid_argument("max_iterations: must be >= 0");
  if (!std::isfinite(o.max_distance) || o.max_distance <= 0.0)
    throw std::invalid_argument("max_distance: must be a positive finite distance (m)");
  if (!(o.max_normal_angle > 0.0 && o.max_normal_angle <= kPi))
    throw std::invalid_argument("max_normal_angle: must be in (0, pi] radians");
  if (!(o.rotation_tolerance >= 0.0) || !std::isfinite(o.rotation_tolerance))
    throw std::invalid_argument("rotation_tolerance: must be a finite angle >= 0 (rad)");
  if (!(o.translation_tolerance >= 0.0) || !std::isfinite(o.translation_tolerance))
    throw std::invalid_argument("translation_tolerance: must be a finite length >= 0 (m)");
  if (!std::isfinite(o.kernel_scale) || o.kernel_scale <= 0.0)
    throw std::invalid_argument("kernel_scale: must be positive and finite (m)");
  const int min_needed = o.method == IcpMethod::kPointToPoint ? 3 : 6;
  if (o.min_correspondences < min_needed)
    throw std::invalid_argument("min_correspondences: must be >= " + std::to_string(min_needed) + " for this method");
  if (o.num_threads < 0) throw std::invalid_argument("num_threads: must be >= 0 (0 = all)");
  if (o.normal_neighbours < 3) throw std::invalid_argument("normal_neighbours: must be >= 3");
  if (o.covariance_neighbours < 3) throw std::invalid_argument("covariance_neighbours: must be >= 3");
  if (!(o.covariance_epsilon > 0.0 && o.covariance_epsilon <= 1.0))
    throw std::invalid_argument("covariance_epsilon: must be in (0, 1]");
}

IcpResult icp(const Points& source, const Points& target, const Eigen::Matrix4d& T_init, const IcpOptions& options,
              const Points* source_normals, const Points* target_normals, const Covariances* source_covariances,
              const Covariances* target_covariances) {
  validate_options(options);
  require_cloud(source, "source");
  require_cloud(target, "target");
  if (source_normals) require_normals(*source_normals, source.rows(), "source_normals", true);
  if (target_normals) require_normals(*target_normals, target.rows(), "target_normals", true);
  const bool gicp = options.method == IcpMethod::kGicp;
  if (source_covariances) require_covariances(*source_covariances, source.rows(), "source_covariances");
  if (target_covariances) require_covariances(*target_covariances, target.rows(), "target_covariances");
  Covariances estimated_source_cov, estimated_target_cov;
  if (gicp && !source_covariances) {
    if (source.rows() < 3) throw std::invalid_argument("source: need >= 3 points for covariances");
    estimated_source_cov = estimate_covariances_knn(source, options.covariance_neighbours, options.covariance_epsilon,
                                                    options.num_threads);
    source_covariances = &estimated_source_cov;
  }
  const bool needs_target_normals = options.method == IcpMethod::kPointToPlane ||
                                    options.method == IcpMethod::kSymmetric || options.max_normal_angle < kPi;
  const bool needs_source_normals = options.method == IcpMethod::kSymmetric || options.max_normal_angle < kPi;
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Points estimated_source, estimated_target;
  if (needs_target_normals && !target_normals) {
    if (target.rows() < 3) throw std::invalid_argument("target: need >= 3 points for normals");
    estimated_target = estimate_normals_knn(target, options.normal_neighbours, origin, options.num_threads);
    target_normals = &estimated_target;
  }
  if (needs_source_normals && !source_normals) {
    if (source.rows() < 3) throw std::invalid_argument("source: need >= 3 points for normals");
    estimated_source = estimate_normals_knn(source, options.normal_neighbours, origin, options.num_threads);
    source_normals = &estimated_source;
  }
  if (!needs_target_normals) target_normals = nullptr;
  if (!needs_source_normals) source_normals = nullptr;
  const KdTree tree(target);
  if (gicp && !target_covariances) {
    if (target.rows() < 3) throw std::invalid_argument("target: need >= 3 points for covariances");
    estimated_target_cov = estimate_covariances_knn(target, tree, options.covariance_neighbours,
                                                    options.covariance_epsilon, options.num_threads);
    target_covariances = &estimated_target_cov;
  }
  auto associate = [&tree](const Eigen::Vector3d& p, double max_d2, Eigen::Index* j, double* d2) {
    *j = tree.nearest(p, max_d2, d2);
    return *j >= 0;
  };
  return run_icp(source, source_normals, target, target_normals, associate, T_init, options,
                 &tree,  // exact nearest neighbours: cached searches are valid
                 gicp ? source_covariances : nullptr, gicp ? target_covariances : nullptr);
}

cv::Rect projective_region(const Points& source, const Eigen::Matrix3d& K, const Eigen::Matrix4d& T_init, int width,
                           int height, int window) {
  const cv::Rect whole(0, 0, width, height);
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
  const Eigen::Matrix3d R = T_init.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_init.topRightCorner<3, 1>();
  for (Eigen::Index i = 0; i < source.rows(); ++i) {
    const Eigen::Vector3d p = R * source.row(i).transpose() + t;
    if (!(p.z() > 0.0)) return whole;  // a point behind the camera: no box
    const Eigen::Vector3d uvw = K * p;
    const double u = uvw.x() / uvw.z(), v = uvw.y() / uvw.z();
    if (!std::isfinite(u) || !std::isfinite(v)) return whole;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  if (!(u1 >= u0) || !(v1 >= v0)) return whole;
  // half the box's size on every side (and at least 32 px), beyond the association window
  const double margin = std::max(32.0, 0.5 * std::max(u1 - u0, v1 - v0)) + window + 1;
  const double x0 = std::max(0.0, std::floor(u0 - margin)), y0 = std::max(0.0, std::floor(v0 - margin));
  const double x1 = std::min(static_cast<double>(width), std::ceil(u1 + margin) + 1);
  const double y1 = std::min(static_cast<double>(height), std::ceil(v1 + margin) + 1);
  if (!(x1 > x0) || !(y1 > y0)) return whole;  // entirely outside: the whole frame as before
  return cv::Rect(static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0), static_cast<int>(y1 - y0));
}

IcpResult icp_projective(const Points& source, const cv::Mat& depth, const Eigen::Matrix3d& K, double depth_scale,
                         const Eigen::Matrix4d& T_init, const IcpOptions& options, int window,
                         const Points* source_normals) {
  return icp_projective_passes(source, depth, K, depth_scale, T_init, options, {1.0}, window, source_normals);
}

IcpResult icp_projective_passes(const Points& source, const cv::Mat& depth, const Eigen::Matrix3d& K,
                                double depth_scale, const Eigen::Matrix4d& T_init, const IcpOptions& options,
                                const std::vector<double>& passes, int window, const Points* source_normals) {
  validate_options(options);
  if (options.method == IcpMethod::kGicp)
    throw std::invalid_argument(
        "method: 'gicp' is not available for projective ICP (it needs "
        "target covariances); use point_to_plane or icp() on the points");
  if (passes.empty()) throw std::invalid_argument("passes: expected at least one pass");
  for (double f : passes)
    if (!(std::isfinite(f) && f > 0.0))
      throw std::invalid_argument("passes: expected positive finite fractions of max_distance, got " +
                                  std::to_string(f));
  require_cloud(source, "source");
  if (window < 0 || window > 10) throw std::invalid_argument("window: must be in [0, 10] pixels");
  if (source_normals) require_normals(*source_normals, source.rows(), "source_normals", true);
  // Only the region the source can reach is back-projected and gets normals: a whole
  // 640x480 frame per call costs more than the ICP itself on an object of a few thousand
  // pixels. The region is the source's box at T_init plus a margin for the motion; the
  // passes share it (the margin covers what one pass moves), and the normals of one depth
  // jump (measured: about 1 ms of a 2 ms pass on a 15 cm object).
  const bool image = !depth.empty() && depth.dims == 2;  // else depth_to_points says what is wrong
  const cv::Rect roi = image ? projective_region(source, K, T_init, depth.cols, depth.rows, window) : cv::Rect();
  Eigen::Matrix3d K_roi = K;
  K_roi(0, 2) -= roi.x;
  K_roi(1, 2) -= roi.y;
  const cv::Mat depth_roi = image ? depth(roi) : depth;
  const Points organized = depth_to_points(depth_roi, K_roi, depth_scale, true);
  const int H = roi.height, W = roi.width;
  const bool needs_target_normals = options.method != IcpMethod::kPointToPoint || options.max_normal_angle < kPi;
  const bool needs_source_normals = options.method == IcpMethod::kSymmetric || options.max_normal_angle < kPi;
  if (needs_source_normals && !source_normals)
    throw std::invalid_argument(
        "source_normals: required by the symmetric objective and by "
        "max_normal_angle < pi");
  if (!needs_source_normals) source_normals = nullptr;
  const double fx = K_roi(0, 0), fy = K_roi(1, 1), cx = K_roi(0, 2), cy = K_roi(1, 2), s = K_roi(0, 1);
  auto associate = [&](const Eigen::Vector3d& p, double max_d2, Eigen::Index* j, double* d2) {
    if (!(p.z() > 0.0)) return false;
    const double u = fx * p.x() / p.z() + s * p.y() / p.z() + cx;
    const double v = fy * p.y() / p.z() + cy;
    if (!(u > -0.5 - window && u < W - 0.5 + window && v > -0.5 - window && v < H - 0.5 + window)) return false;
    const int ui = static_cast<int>(std::lround(u)), vi = static_cast<int>(std::lround(v));
    double best = max_d2;
    Eigen::Index best_j = -1;
    for (int dv = -window; dv <= window; ++dv) {
      const int vv = vi + dv;
      if (vv < 0 || vv >= H) continue;
      for (int du = -window; du <= window; ++du) {
        const int uu = ui + du;
        if (uu < 0 || uu >= W) continue;
        const Eigen::Index idx = static_cast<Eigen::Index>(vv) * W + uu;
        const double dist2 = (organized.row(idx).transpose() - p).squaredNorm();  // NaN fails <
        if (dist2 < best) {
          best = dist2;
          best_j = idx;
        }
      }
    }
    if (best_j < 0) return false;
    *j = best_j;
    *d2 = best;
    return true;
  };
  Points normals;
  double normals_jump = -1.0;  // the depth jump `normals` were estimated with
  IcpResult result;
  Eigen::Matrix4d T = T_init;
  int iterations = 0;
  for (double fraction : passes) {
    IcpOptions o = options;
    o.max_distance = options.max_distance * fraction;
    if (needs_target_normals) {
      const double jump = std::max(4.0 * o.max_distance, 0.05);
      if (jump != normals_jump) {
        normals = estimate_normals_organized(organized, H, W, Eigen::Vector3d::Zero(), jump);
        normals_jump = jump;
      }
    }
    result = run_icp(source, source_normals, organized, needs_target_normals ? &normals : nullptr, associate, T, o,
                     nullptr);  // window search: no caching
    T = result.T_target_source;
    iterations += result.iterations;
  }
  result.iterations = iterations;
  return result;
}

}  // namespace posemotion::icp
