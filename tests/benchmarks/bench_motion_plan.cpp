// Benchmark of motion planning (issue 3: "C++ time to plan one motion, target below 2 us").
// Times, in CPU time of this thread (the machine is shared: the minimum over repeats is
// reported), planning one Motion per case type and the screw search alone with the fast
// search (ScrewSearch::Fast, the default) against the first planner's nested golden
// sections (ScrewSearch::NestedGolden) in the same run, with the planned durations of both.
// Poses: the report's bottle-pouring example (python/posemotion/report_example.py), then
// random screws whose greedy choice is not near-optimal (searched), drawn like the property
// test's (tests/cpp/motion/test_motion_property.cpp): per-case time percentiles and the
// ratio of planned durations fast / reference.
//
// Usage: build/bench/tests/benchmarks/bench_motion_plan [repeats]
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "motion/motion.hpp"

namespace m = posemotion::motion;

namespace {
double thread_cpu_ns() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
}

// Minimum over repeats of the CPU time per call of fn, each repeat calling it n times.
double min_ns_per_call(const std::function<double()>& fn, int n, int repeats, double* sink) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = thread_cpu_ns();
    for (int i = 0; i < n; ++i) *sink += fn();
    best = std::min(best, (thread_cpu_ns() - t0) / n);
  }
  return best;
}

Eigen::Matrix4d pose(std::initializer_list<double> rows) {
  Eigen::Matrix4d H;
  auto it = rows.begin();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) H(r, c) = *it++;
  H.row(3) << 0, 0, 0, 1;
  return H;
}

m::MotionLimits limits(double v, double a, double j, double w = 1.0, double aw = 2.0, double jw = 10.0) {
  return {m::Limit::norm(v),  m::Limit::norm(w), m::Limit::norm(a),
          m::Limit::norm(aw), m::Limit::norm(j), m::Limit::norm(jw)};
}
}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  const Eigen::Matrix4d H0 = pose({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, -0.65});
  const Eigen::Matrix4d H1 = pose({0.2334, 0, -0.9724, 0.632, 0, 1, 0, 0, 0.9724, 0, 0.2334, -0.1517});
  const Eigen::Matrix4d H3 = pose({1, 0, 0, 0.15, 0, 0, -1, 0.46, 0, 1, 0, -0.32});
  const Eigen::Matrix4d H4 = pose({1, 0, 0, 0.15, 0, 0, -1, 0.5, 0, 1, 0, -0.3});
  const Eigen::Matrix4d H5 = pose({0, -1, 0, 0.15, 0, 0, -1, 0.5, 1, 0, 0, -0.3});
  m::MotionLimits per_axis = limits(0.2, 0.5, 2.0);
  per_axis.linear_acceleration = m::Limit::axes({0.5, 0.3, 0.4});
  per_axis.linear_jerk = m::Limit::axes({2.0, 1.5, 1.0});
  struct Case {
    std::string name;
    Eigen::Matrix4d A, B;
    m::MotionLimits lim;
  };
  const Case cases[] = {
      {"linear (H3->H4)", H3, H4, limits(0.2, 0.5, 2.0)},
      {"pure rotation (H4->H5)", H4, H5, limits(0.2, 0.5, 2.0)},
      {"screw, helix bounds slack (H0->H1)", H0, H1, limits(0.2, 50.0, 200.0)},
      {"screw, helix bounds binding (H0->H1)", H0, H1, limits(0.2, 0.5, 2.0)},
      {"screw, binding, per-axis a/j (H0->H1)", H0, H1, per_axis},
      {"screw, binding, tight a (H0->H1)", H0, H1, limits(0.2, 0.1, 2.0)},
  };
  double sink = 0.0;
  std::printf("CPU time per call (min over %d repeats), ns; durations in s\n", repeats);
  std::printf("%-40s | %10s | %12s | %12s | %7s | %12s | %12s | %9s | %s\n", "case", "Motion", "search fast",
              "search ref", "ref/fast", "T fast", "T ref", "T f/ref", "searched");
  for (const Case& c : cases) {
    const m::Motion motion(c.A, c.B, c.lim);
    const m::PathGeometry& path = motion.path();
    const int n = 20000;
    const double t_motion = min_ns_per_call([&] { return m::Motion(c.A, c.B, c.lim).duration(); }, n, repeats, &sink);
    auto plan = [&](m::ScrewSearch s) { return m::choose_profile_limits(path, c.lim, s); };
    const double t_fast = min_ns_per_call([&] { return plan(m::ScrewSearch::Fast).velocity; }, n, repeats, &sink);
    const double t_ref =
        min_ns_per_call([&] { return plan(m::ScrewSearch::NestedGolden).velocity; }, n / 10, repeats, &sink);
    const double D = path.kind == m::MotionKind::Linear ? path.length : path.screw.angle;
    auto duration = [&](const m::ProfileLimits& p) {
      return m::SoftMotionProfile::duration_of(D, p.velocity, p.acceleration, p.jerk);
    };
    const double T_fast = duration(plan(m::ScrewSearch::Fast)), T_ref = duration(plan(m::ScrewSearch::NestedGolden));
    std::printf("%-40s | %10.1f | %12.1f | %12.1f | %7.2f | %12.9f | %12.9f | %9.6f | %s\n", c.name.c_str(), t_motion,
                t_fast, t_ref, t_ref / t_fast, T_fast, T_ref, T_fast / T_ref,
                motion.profile_limits().searched ? "yes" : "no");
  }

  // Random searched screws.
  std::mt19937_64 rng(20261213);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto decade = [&](double lo, double hi) { return std::pow(10.0, uniform(lo, hi)); };
  auto unit = [&] {
    std::normal_distribution<double> nd(0.0, 1.0);
    return Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized();
  };
  auto limit = [&] {
    const double scale = decade(-3.0, 3.0);
    if (uniform(0, 1) < 0.5) return m::Limit::norm(scale);
    return m::Limit::axes({scale * decade(0, 1), scale * decade(0, 1), scale * decade(0, 1)});
  };
  const int wanted = 300;
  std::vector<double> t_fast, t_ref, ratio;
  for (int tries = 0; static_cast<int>(t_fast.size()) < wanted && tries < 100 * wanted; ++tries) {
    Eigen::Matrix4d A = Eigen::Matrix4d::Identity(), B = Eigen::Matrix4d::Identity();
    A.topLeftCorner<3, 3>() = Eigen::AngleAxisd(uniform(0, 3.14159), unit()).toRotationMatrix();
    B.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(uniform(0.01, 3.14159), unit()).toRotationMatrix() * A.topLeftCorner<3, 3>();
    B.topRightCorner<3, 1>() = decade(-2, 0.3) * unit();
    const m::MotionLimits lim{limit(), limit(), limit(), limit(), limit(), limit()};
    const m::Motion motion(A, B, lim);
    if (!motion.profile_limits().searched) continue;
    t_fast.push_back(min_ns_per_call([&] { return m::Motion(A, B, lim).duration(); }, 100, 3, &sink));
    const m::ProfileLimits ref = m::choose_profile_limits(motion.path(), lim, m::ScrewSearch::NestedGolden);
    t_ref.push_back(
        t_fast.back() -
        min_ns_per_call([&] { return m::choose_profile_limits(motion.path(), lim).velocity; }, 100, 3, &sink) +
        min_ns_per_call(
            [&] { return m::choose_profile_limits(motion.path(), lim, m::ScrewSearch::NestedGolden).velocity; }, 20, 3,
            &sink));
    ratio.push_back(motion.duration() /
                    m::SoftMotionProfile::duration_of(motion.screw().angle, ref.velocity, ref.acceleration, ref.jerk));
  }
  auto pct = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
  };
  std::printf(
      "\n%zu random searched screws: plan one Motion, CPU ns (reference = same Motion with the nested\n"
      "golden search instead):\n",
      t_fast.size());
  std::printf("%-28s | %10s | %10s | %10s | %10s\n", "", "median", "p90", "p99", "max");
  std::printf("%-28s | %10.1f | %10.1f | %10.1f | %10.1f\n", "fast (default)", pct(t_fast, 0.5), pct(t_fast, 0.9),
              pct(t_fast, 0.99), pct(t_fast, 1.0));
  std::printf("%-28s | %10.1f | %10.1f | %10.1f | %10.1f\n", "reference (nested golden)", pct(t_ref, 0.5),
              pct(t_ref, 0.9), pct(t_ref, 0.99), pct(t_ref, 1.0));
  std::printf("%-28s | %10.6f | %10.6f | %10.6f | %10.6f  (min %.6f)\n", "duration fast / reference", pct(ratio, 0.5),
              pct(ratio, 0.9), pct(ratio, 0.99), pct(ratio, 1.0), pct(ratio, 0.0));
  std::printf("(checksum %g)\n", sink);
  return 0;
}
