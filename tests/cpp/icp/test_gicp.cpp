// Generalized ICP (plane-to-plane, Segal et al. RSS 2009): covariance regularisation,
// the per-correspondence cost and Jacobian against finite differences, exact recovery
// on synthetic data, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <functional>
#include <random>
#include <stdexcept>

#include "bunny_fixture.hpp"
#include "icp/covariance.hpp"
#include "icp/gicp_terms.hpp"
#include "icp/icp.hpp"
#include "icp/point_ops.hpp"

namespace posemotion::test {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

icp::Points bunny_3mm() { return icp::voxel_downsample(load_points("bun000.ply"), 0.003); }

Eigen::Matrix3d random_rotation(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, max_angle);
  return Eigen::AngleAxisd(u(rng), Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized()).toRotationMatrix();
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

TEST(GicpCovariance, PlanePointsGetEpsilonAlongTheNormalAndOneInThePlane) {
  // Jittered samples of the plane z = 0.5 x: the regularised covariance has eigenvalue
  // epsilon along the plane normal and 1 on every in-plane direction.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.001, 0.001);
  icp::Points P(400, 3);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      const double x = 0.01 * i + u(rng), y = 0.01 * j + u(rng);
      P.row(i * 20 + j) << x, y, 0.5 * x;
    }
  const double eps = 1e-3;
  const icp::Covariances C = icp::estimate_covariances_knn(P, 8, eps);
  ASSERT_EQ(C.size(), 400u);
  const Eigen::Vector3d n = Eigen::Vector3d(-0.5, 0.0, 1.0).normalized();
  const Eigen::Vector3d t1 = Eigen::Vector3d(1.0, 0.0, 0.5).normalized(), t2 = Eigen::Vector3d::UnitY();
  for (const auto& c : C) {
    EXPECT_NEAR(n.dot(c * n), eps, 1e-9);
    EXPECT_NEAR(t1.dot(c * t1), 1.0, 1e-9);
    EXPECT_NEAR(t2.dot(c * t2), 1.0, 1e-9);
    EXPECT_NEAR((c * n - eps * n).norm(), 0.0, 1e-9);
  }
  // Collinear neighbours span no plane: the identity, not an arbitrary disc.
  icp::Points line(10, 3);
  for (int i = 0; i < 10; ++i) line.row(i) << 0.01 * i, 0.02 * i, 0.0;
  for (const auto& c : icp::estimate_covariances_knn(line, 4, eps))
    EXPECT_NEAR((c - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

TEST(GicpTerm, InformationResidualAndJacobianMatchTheDefinitionAndFiniteDifferences) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const double eps = 1e-3, scale = 2.0 * eps;
  auto random_plane_cov = [&] {
    const Eigen::Matrix3d U = random_rotation(rng, M_PI);
    return Eigen::Matrix3d(U * Eigen::Vector3d(eps, 1.0, 1.0).asDiagonal() * U.transpose());
  };
  const Eigen::Matrix3d R = random_rotation(rng, 0.5);
  const Eigen::Vector3d pivot(u(rng), u(rng), u(rng));
  // Twenty correspondences (p, q, C_s, C_t); M is held at its value at the current pose,
  // as Gauss-Newton does, so the cost below is the one the normal equations describe.
  struct Pair {
    Eigen::Vector3d p, q;
    Eigen::Matrix3d Cs, Ct;
  };
  std::vector<Pair> pairs;
  for (int k = 0; k < 20; ++k)
    pairs.push_back({Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng)),
                     random_plane_cov(), random_plane_cov()});
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  std::vector<icp::GicpTerm> terms;
  for (const Pair& pr : pairs) {
    const icp::GicpTerm t = icp::gicp_term(pr.p, pr.q, pr.Ct, R * pr.Cs * R.transpose(), pivot, scale);
    // M by its definition (Segal eq. 2), via an independent solver.
    const Eigen::Matrix3d C = pr.Ct + R * pr.Cs * R.transpose();
    const Eigen::Matrix3d M_ref = scale * C.ldlt().solve(Eigen::Matrix3d::Identity());
    EXPECT_LT((t.M - M_ref).norm(), 1e-9 * M_ref.norm());
    EXPECT_NEAR(t.r * t.r, (pr.p - pr.q).dot(M_ref * (pr.p - pr.q)), 1e-12);
    // J by central differences of e(xi) = exp(w) (p - c) + c + v - q.
    auto e_of = [&](const Vector6d& xi) -> Eigen::Vector3d {
      const double a = xi.head<3>().norm();
      const Eigen::Matrix3d Rw =
          a > 0 ? Eigen::AngleAxisd(a, xi.head<3>() / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
      return Rw * (pr.p - pivot) + pivot + xi.tail<3>() - pr.q;
    };
    for (int d = 0; d < 6; ++d) {
      Vector6d h = Vector6d::Zero();
      h(d) = 1e-6;
      const Eigen::Vector3d col = (e_of(h) - e_of(-h)) / 2e-6;
      EXPECT_LT((col - t.J.col(d)).norm(), 1e-8) << "column " << d;
    }
    icp::gicp_accumulate(t, 1.0, H, g);
    terms.push_back(t);
  }
  // The accumulated gradient is that of 1/2 sum e^T M e, the accumulated H its Gauss-Newton
  // Hessian sum J^T M J (exact here: e is affine in (w, v) to first order).
  auto half_cost = [&](const Vector6d& xi) {
    double s = 0.0;
    for (size_t k = 0; k < pairs.size(); ++k) {
      const double a = xi.head<3>().norm();
      const Eigen::Matrix3d Rw =
          a > 0 ? Eigen::AngleAxisd(a, xi.head<3>() / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
      const Eigen::Vector3d e = Rw * (pairs[k].p - pivot) + pivot + xi.tail<3>() - pairs[k].q;
      s += 0.5 * e.dot(terms[k].M * e);
    }
    return s;
  };
  for (int d = 0; d < 6; ++d) {
    Vector6d h = Vector6d::Zero();
    h(d) = 1e-6;
    EXPECT_NEAR((half_cost(h) - half_cost(-h)) / 2e-6, g(d), 1e-6 * (1.0 + g.norm())) << d;
  }
  Matrix6d H_ref = Matrix6d::Zero();
  for (const auto& t : terms) H_ref += t.J.transpose() * t.M * t.J;
  EXPECT_LT((H - H_ref).norm(), 1e-12 * H_ref.norm());
  EXPECT_LT((H - H.transpose()).norm(), 1e-12 * H.norm());

  // Scale: for coinciding planes r^2 = (n.e)^2 + epsilon |e_tangent|^2 (metres, gicp_terms.hpp).
  const Eigen::Matrix3d U = random_rotation(rng, M_PI);
  const Eigen::Matrix3d Cp = U * Eigen::Vector3d(eps, 1.0, 1.0).asDiagonal() * U.transpose();
  const Eigen::Vector3d n = U.col(0), e = 0.003 * n + 0.004 * U.col(1);
  const icp::GicpTerm t = icp::gicp_term(e, Eigen::Vector3d::Zero(), Cp, Cp, pivot, scale);
  EXPECT_NEAR(t.r * t.r, 0.003 * 0.003 + eps * 0.004 * 0.004, 1e-15);
}

TEST(Gicp, RecoversAnExactTransformOnSyntheticData) {
  // source = target moved by T_true^-1, so T_true is the exact solution; gicp from the
  // identity (5.7 deg, 5 mm away) must reach it to numerical precision and say converged.
  const icp::Points target = bunny_3mm();
  Eigen::Matrix4d T_true = Eigen::Matrix4d::Identity();
  T_true.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.1, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
  T_true.topRightCorner<3, 1>() = Eigen::Vector3d(0.005, -0.002, 0.001);
  const icp::Points source =
      (target.rowwise() - T_true.topRightCorner<3, 1>().transpose()) * T_true.topLeftCorner<3, 3>();
  icp::IcpOptions o;
  o.method = icp::IcpMethod::kGicp;
  o.max_iterations = 50;
  o.max_distance = 0.02;
  const icp::IcpResult r = icp::icp(source, target, Eigen::Matrix4d::Identity(), o);
  EXPECT_TRUE(r.converged) << r.reason;
  EXPECT_LT(rotation_error_deg(r.T_target_source, T_true), 1e-4);
  EXPECT_LT(translation_error(r.T_target_source, T_true), 1e-6);
  EXPECT_NEAR(r.fitness, 1.0, 1e-12);
  EXPECT_LT(r.rmse, 1e-6);
  EXPECT_GT(r.iterations, 1);
  // An iteration cap below what it needs is reported as such.
  o.max_iterations = 1;
  const icp::IcpResult capped = icp::icp(source, target, Eigen::Matrix4d::Identity(), o);
  EXPECT_FALSE(capped.converged);
  EXPECT_EQ(capped.reason, "max_iterations reached");
  // Robust kernels keep the exact solution on outlier-free data.
  o.max_iterations = 50;
  for (auto kernel : {icp::RobustKernel::kHuber, icp::RobustKernel::kTukey, icp::RobustKernel::kCauchy}) {
    o.kernel = kernel;
    o.kernel_scale = 0.005;
    const icp::IcpResult k = icp::icp(source, target, Eigen::Matrix4d::Identity(), o);
    EXPECT_LT(rotation_error_deg(k.T_target_source, T_true), 1e-3) << static_cast<int>(kernel);
  }
}

TEST(Gicp, GivenCovariancesAndThreadCountsGiveTheSameResult) {
  const icp::Points target = bunny_3mm();
  const icp::Points source = icp::voxel_downsample(load_points("bun045.ply"), 0.003);
  const Eigen::Matrix4d T_gt = T_bun000_bun045();
  icp::IcpOptions o;
  o.method = icp::IcpMethod::kGicp;
  o.max_distance = 0.01;
  o.covariance_neighbours = 10;
  o.num_threads = 1;
  const icp::IcpResult a = icp::icp(source, target, T_gt, o);
  const icp::Covariances cs = icp::estimate_covariances_knn(source, 10, o.covariance_epsilon, 1);
  const icp::Covariances ct = icp::estimate_covariances_knn(target, 10, o.covariance_epsilon, 1);
  o.num_threads = 2;
  const icp::IcpResult b = icp::icp(source, target, T_gt, o, nullptr, nullptr, &cs, &ct);
  o.num_threads = 3;
  const icp::IcpResult c = icp::icp(source, target, T_gt, o);
  EXPECT_EQ(a.T_target_source, b.T_target_source);  // bit-identical
  EXPECT_EQ(a.T_target_source, c.T_target_source);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_TRUE(a.converged) << a.reason;
  // Different covariances do change the answer (the given ones are really used).
  icp::Covariances iso(ct.size(), Eigen::Matrix3d::Identity());
  const icp::IcpResult d = icp::icp(source, target, T_gt, o, nullptr, nullptr, &cs, &iso);
  EXPECT_NE(a.T_target_source, d.T_target_source);
}

TEST(Gicp, APeriodTwoCycleStopsEarlyAndIsNotCalledConverged) {
  // bun045 -> bun000 at 2.5 mm, 2 cm cut, from the bun.conf pose: some points alternate
  // between two nearest neighbours and the pose between two states 5e-6 rad apart
  // (small_gicp does the same and runs to its iteration cap). The loop must notice, stop
  // with converged = false and say why; the returned pose really is the one of two
  // updates earlier.
  const icp::Points target = icp::voxel_downsample(load_points("bun000.ply"), 0.0025);
  const icp::Points source = icp::voxel_downsample(load_points("bun045.ply"), 0.0025);
  const Eigen::Matrix4d T_gt = T_bun000_bun045();
  icp::IcpOptions o;
  o.method = icp::IcpMethod::kGicp;
  o.max_iterations = 100;
  o.max_distance = 0.02;
  const icp::Covariances cs = icp::estimate_covariances_knn(source, 20);
  const icp::Covariances ct = icp::estimate_covariances_knn(target, 20);
  const icp::IcpResult r = icp::icp(source, target, T_gt, o, nullptr, nullptr, &cs, &ct);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.reason.rfind("cycling:", 0), 0u) << r.reason;
  ASSERT_GE(r.iterations, 3);
  EXPECT_LT(r.iterations, 20);
  o.max_iterations = r.iterations - 2;
  const icp::IcpResult back = icp::icp(source, target, T_gt, o, nullptr, nullptr, &cs, &ct);
  o.max_iterations = r.iterations - 1;
  const icp::IcpResult other = icp::icp(source, target, T_gt, o, nullptr, nullptr, &cs, &ct);
  EXPECT_LT(rotation_error_deg(r.T_target_source, back.T_target_source), 1e-6 * 180.0 / M_PI);
  EXPECT_LT(translation_error(r.T_target_source, back.T_target_source), 1e-6);
  // ... and the state in between differs by more than the tolerance (a real cycle).
  EXPECT_GT(rotation_error_deg(r.T_target_source, other.T_target_source), 1e-6 * 180.0 / M_PI);
}

TEST(GicpBadInput, ThrowsNamingTheArgument) {
  const icp::Points good = bunny_3mm();
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  icp::IcpOptions o;
  o.method = icp::IcpMethod::kGicp;
  const icp::Covariances cov = icp::estimate_covariances_knn(good, 10);
  icp::IcpOptions bad = o;
  bad.covariance_neighbours = 2;
  EXPECT_EQ(message_of([&] { icp::icp(good, good, I, bad); }).rfind("covariance_neighbours:", 0), 0u);
  bad = o;
  bad.covariance_epsilon = 0.0;
  EXPECT_EQ(message_of([&] { icp::icp(good, good, I, bad); }).rfind("covariance_epsilon:", 0), 0u);
  bad.covariance_epsilon = std::nan("");
  EXPECT_EQ(message_of([&] { icp::icp(good, good, I, bad); }).rfind("covariance_epsilon:", 0), 0u);
  const icp::Covariances short_cov(cov.begin(), cov.begin() + 5);
  EXPECT_EQ(message_of([&] {
              icp::icp(good, good, I, o, nullptr, nullptr, &short_cov);
            }).rfind("source_covariances: expected", 0),
            0u);
  icp::Covariances c2 = cov;
  c2[3](0, 1) += 0.5;
  EXPECT_EQ(message_of([&] { icp::icp(good, good, I, o, nullptr, nullptr, &cov, &c2); }),
            "target_covariances: covariance 3 is not symmetric");
  c2 = cov;
  c2[4] = -Eigen::Matrix3d::Identity();
  EXPECT_EQ(message_of([&] {
              icp::icp(good, good, I, o, nullptr, nullptr, &cov, &c2);
            }).rfind("target_covariances: covariance 4 is not positive definite", 0),
            0u);
  c2 = cov;
  c2[7](2, 2) = std::nan("");
  EXPECT_EQ(message_of([&] { icp::icp(good, good, I, o, nullptr, nullptr, &c2, &cov); }),
            "source_covariances: covariance 7 is not finite");
  EXPECT_EQ(message_of([&] { icp::estimate_covariances_knn(good.topRows(2), 3); }).rfind("points:", 0), 0u);
  cv::Mat depth(10, 10, CV_32F, cv::Scalar(1.0f));
  Eigen::Matrix3d K;
  K << 100.0, 0.0, 5.0, 0.0, 100.0, 5.0, 0.0, 0.0, 1.0;
  EXPECT_EQ(message_of([&] { icp::icp_projective(good, depth, K, 1.0, I, o); }).rfind("method:", 0), 0u);
  // Too few correspondences is a result, not an exception, as for the other methods.
  Eigen::Matrix4d far = I;
  far(0, 3) = 1.0;
  const icp::IcpResult r = icp::icp(good, good, far, o);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.reason.rfind("too few correspondences", 0), 0u) << r.reason;
}

}  // namespace
}  // namespace posemotion::test
