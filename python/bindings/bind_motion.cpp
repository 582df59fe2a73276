// Bindings of the motion component (cpp/motion): limits, the 1-DoF soft motion profile,
// point-to-point motions and sequences, with vectorised sampling (the loop over times
// runs in C++ without the GIL).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "bindings.hpp"
#include "geometry/rigid.hpp"
#include "motion/jerk_profile.hpp"
#include "motion/motion.hpp"
#include "motion/motion_sequence.hpp"
#include "motion/soft_motion_profile.hpp"

namespace py = pybind11;
namespace mo = posemotion::motion;

namespace posemotion::bindings {
namespace {
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Array as_array(const py::handle& obj, const std::string& name) {
  Array a;
  if (!py::isinstance<py::str>(obj)) a = Array::ensure(obj);
  if (!a) throw std::invalid_argument(name + ": expected a number or a numeric array");
  return a;
}

Eigen::Matrix4d pose_arg(const py::handle& obj, const std::string& name) {
  return matrix_of<4, 4>(py::reinterpret_borrow<py::object>(obj), name);
}

// A limit: a float (bound on the norm) or a length-3 sequence (bound per world axis).
mo::Limit limit_arg(const py::handle& obj, const char* name) {
  as_numeric_array(py::reinterpret_borrow<py::object>(obj), name);  // refuses bools and strings
  const Array a = as_array(obj, name);
  mo::Limit l;
  if (a.ndim() == 0) {
    l = mo::Limit::norm(a.data()[0]);
  } else if (a.ndim() == 1 && a.shape(0) == 3) {
    l = mo::Limit::axes({a.data()[0], a.data()[1], a.data()[2]});
  } else {
    throw std::invalid_argument(std::string(name) +
                                ": expected a float (norm bound) or 3 values (per-axis bounds), got " + describe(a));
  }
  return l;
}

py::object limit_value(const mo::Limit& l) {
  if (!l.per_axis) return py::float_(l.value.x());
  Array out(3);
  for (int i = 0; i < 3; ++i) out.mutable_data()[i] = l.value[i];
  return std::move(out);
}

// At most 2^24 times per call (the four outputs of `sample` take 544 bytes per time: 9 GiB);
// longer runs are sampled in chunks.
constexpr py::ssize_t kMaxSamples = py::ssize_t{1} << 24;
void require_sample_budget(py::ssize_t n) {
  if (n > kMaxSamples)
    throw std::invalid_argument("t: " + std::to_string(n) + " times are more than the budget of " +
                                std::to_string(kMaxSamples) + " per call; sample in chunks");
}

// Evaluate f at a scalar time or at every time of a 1-D array; out_shape is the shape of one
// result (e.g. {4, 4} or {6}). Times are read before the GIL is released.
template <class Fill>
py::object sample(const py::handle& t_obj, std::vector<py::ssize_t> out_shape, Fill fill) {
  const Array t = as_array(t_obj, "t");
  if (t.ndim() > 1) throw std::invalid_argument("t: expected a float or a 1-D array of times, got " + describe(t));
  py::ssize_t item = 1;
  for (auto s : out_shape) item *= s;
  const bool scalar = t.ndim() == 0;
  const py::ssize_t n = scalar ? 1 : t.shape(0);
  require_sample_budget(n);
  std::vector<py::ssize_t> shape;
  if (!scalar) shape.push_back(n);
  shape.insert(shape.end(), out_shape.begin(), out_shape.end());
  if (scalar && out_shape.empty()) {  // a float in, a float out
    double value = 0.0;
    fill(t.data()[0], &value);
    return py::float_(value);
  }
  Array out(shape);
  double* dst = out.mutable_data();
  const double* src = t.data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) fill(src[i], dst + i * item);
  }
  return std::move(out);
}

void store(const Eigen::Matrix4d& H, double* dst) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) dst[4 * r + c] = H(r, c);
}
void store(const geometry::Vector6d& v, double* dst) {
  for (int i = 0; i < 6; ++i) dst[i] = v[i];
}

// The common sampling methods of Motion and MotionSequence.
template <class T, class Cls>
void bind_sampling(Cls& cls) {
  cls.def(
         "pose",
         [](const T& self, const py::object& t) {
           return sample(t, {4, 4}, [&](double ti, double* d) { store(self.pose(ti), d); });
         },
         py::arg("t"), "Set-point pose H(t): float -> (4, 4); array (N,) -> (N, 4, 4).")
      .def(
          "twist",
          [](const T& self, const py::object& t) {
            return sample(t, {6}, [&](double ti, double* d) { store(self.sample(ti).twist, d); });
          },
          py::arg("t"), "[angular velocity; linear velocity of the set-point origin], world frame: (6,) or (N, 6).")
      .def(
          "acceleration",
          [](const T& self, const py::object& t) {
            return sample(t, {6}, [&](double ti, double* d) { store(self.sample(ti).acceleration, d); });
          },
          py::arg("t"), "Time derivative of twist(t): (6,) or (N, 6).")
      .def(
          "jerk",
          [](const T& self, const py::object& t) {
            return sample(t, {6}, [&](double ti, double* d) { store(self.sample(ti).jerk, d); });
          },
          py::arg("t"), "Time derivative of acceleration(t): (6,) or (N, 6).")
      .def(
          "sample",
          [](const T& self, const py::object& t_obj) {
            // All four in one pass over the times: (pose, twist, acceleration, jerk).
            const Array t = as_array(t_obj, "t");
            if (t.ndim() > 1)
              throw std::invalid_argument("t: expected a float or a 1-D array of times, got " + describe(t));
            const bool scalar = t.ndim() == 0;
            const py::ssize_t n = scalar ? 1 : t.shape(0);
            require_sample_budget(n);
            auto shape = [&](std::vector<py::ssize_t> item) {
              if (!scalar) item.insert(item.begin(), n);
              return item;
            };
            Array H(shape({4, 4})), tw(shape({6})), acc(shape({6})), jerk(shape({6}));
            double *dH = H.mutable_data(), *dt = tw.mutable_data(), *da = acc.mutable_data(), *dj = jerk.mutable_data();
            const double* src = t.data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                const mo::SetPoint s = self.sample(src[i]);
                store(s.pose, dH + 16 * i);
                store(s.twist, dt + 6 * i);
                store(s.acceleration, da + 6 * i);
                store(s.jerk, dj + 6 * i);
              }
            }
            return py::make_tuple(H, tw, acc, jerk);
          },
          py::arg("t"), "(pose, twist, acceleration, jerk) at t in one pass: shapes as the single methods.");
}

mo::MotionLimits make_limits(const py::object& lv, const py::object& la, const py::object& lj, const py::object& wv,
                             const py::object& wa, const py::object& wj, const py::object& point) {
  mo::MotionLimits l;
  l.linear_velocity = limit_arg(lv, "linear_velocity");
  l.linear_acceleration = limit_arg(la, "linear_acceleration");
  l.linear_jerk = limit_arg(lj, "linear_jerk");
  l.angular_velocity = limit_arg(wv, "angular_velocity");
  l.angular_acceleration = limit_arg(wa, "angular_acceleration");
  l.angular_jerk = limit_arg(wj, "angular_jerk");
  if (!point.is_none()) l.point = vector_of<3>(point, "point");
  l.validate();
  return l;
}
}  // namespace

void bind_motion(py::module_& m) {
  m.attr("MOTION_ANGLE_TOLERANCE") = mo::kAngleTolerance;
  m.attr("MOTION_POSITION_TOLERANCE") = mo::kPositionTolerance;

  py::class_<mo::MotionLimits>(m, "MotionLimits",
                               "Velocity, acceleration and jerk limits, linear (set-point origin, m/s, "
                               "m/s^2, m/s^3) and angular (rad/s, rad/s^2, rad/s^3). Each is a float "
                               "(bound on the norm) or 3 values (bound per world axis). The linear limits "
                               "hold for `point` (3 values in the moving frame, m; default the origin).")
      .def(py::init(&make_limits), py::kw_only(), py::arg("linear_velocity"), py::arg("linear_acceleration"),
           py::arg("linear_jerk"), py::arg("angular_velocity"), py::arg("angular_acceleration"),
           py::arg("angular_jerk"), py::arg("point") = py::none())
      .def_property_readonly(
          "point", [](const mo::MotionLimits& l) { return Eigen::Vector3d(l.point); },
          "Point of the moving frame (in that frame, m) whose linear velocity, acceleration and jerk are limited.")
      .def_property_readonly("linear_velocity",
                             [](const mo::MotionLimits& l) { return limit_value(l.linear_velocity); })
      .def_property_readonly("linear_acceleration",
                             [](const mo::MotionLimits& l) { return limit_value(l.linear_acceleration); })
      .def_property_readonly("linear_jerk", [](const mo::MotionLimits& l) { return limit_value(l.linear_jerk); })
      .def_property_readonly("angular_velocity",
                             [](const mo::MotionLimits& l) { return limit_value(l.angular_velocity); })
      .def_property_readonly("angular_acceleration",
                             [](const mo::MotionLimits& l) { return limit_value(l.angular_acceleration); })
      .def_property_readonly("angular_jerk", [](const mo::MotionLimits& l) { return limit_value(l.angular_jerk); })
      .def("__repr__", [](const mo::MotionLimits& l) {
        auto f = [](const mo::Limit& x) {
          std::ostringstream s;
          if (x.per_axis) s << "(" << x.value.x() << ", " << x.value.y() << ", " << x.value.z() << ")";
          else s << x.value.x();
          return s.str();
        };
        return "MotionLimits(linear_velocity=" + f(l.linear_velocity) +
               ", linear_acceleration=" + f(l.linear_acceleration) + ", linear_jerk=" + f(l.linear_jerk) +
               ", angular_velocity=" + f(l.angular_velocity) + ", angular_acceleration=" + f(l.angular_acceleration) +
               ", angular_jerk=" + f(l.angular_jerk) + ", point=" + f(mo::Limit::axes(l.point)) + ")";
      });

  py::class_<mo::ScrewParameters>(m, "ScrewParameters",
                                  "Screw of a rotation or screw motion (report eq. 4.19-4.32), world frame.")
      .def_readonly("axis", &mo::ScrewParameters::axis, "Unit rotation axis w-hat.")
      .def_readonly("angle", &mo::ScrewParameters::angle, "Travelled angle theta in [0, pi] (rad).")
      .def_readonly("pitch", &mo::ScrewParameters::pitch, "Signed pitch lambda = (d . w-hat)/theta (m/rad, eq. 4.23).")
      .def_readonly("r", &mo::ScrewParameters::r, "Start position -> axis, perpendicular to it (m, eq. 4.30).")
      .def_readonly("r90", &mo::ScrewParameters::r90, "w-hat x r (eq. 4.31).")
      .def_readonly("axis_point", &mo::ScrewParameters::axis_point, "A point on the axis: p_start + r.")
      .def("r_at", &mo::ScrewParameters::r_at, py::arg("phi"), "r(phi) = cos(phi) r + sin(phi) r90 (eq. 4.32).");

  py::class_<mo::SoftMotionProfile> profile(
      m, "SoftMotionProfile",
      "Time-optimal 7-segment jerk-limited rest-to-rest profile (report eq. 4.50-4.68, corrected). "
      "Times outside [0, duration] are clamped (position 0 or distance, derivatives 0).");
  profile
      .def(py::init<double, double, double, double>(), py::arg("distance"), py::arg("v_max"), py::arg("a_max"),
           py::arg("j_max"))
      .def_property_readonly("distance", &mo::SoftMotionProfile::distance)
      .def_property_readonly("t_j", &mo::SoftMotionProfile::t_j)
      .def_property_readonly("t_a", &mo::SoftMotionProfile::t_a)
      .def_property_readonly("t_v", &mo::SoftMotionProfile::t_v)
      .def_property_readonly("duration", &mo::SoftMotionProfile::duration)
      .def_property_readonly("v_max", &mo::SoftMotionProfile::v_limit)
      .def_property_readonly("a_max", &mo::SoftMotionProfile::a_limit, "Acceleration limit after the sqrt(J V) clamp.")
      .def_property_readonly("j_max", &mo::SoftMotionProfile::j_limit)
      .def_property_readonly("switch_times", [](const mo::SoftMotionProfile& p) {
        const auto s = p.switch_times();
        return std::vector<double>(s.begin(), s.end());
      });
  using P = mo::SoftMotionProfile;
  profile
      .def(
          "position",
          [](const P& p, const py::object& t) {
            return sample(t, {}, [&](double ti, double* d) { *d = p.evaluate(ti).position; });
          },
          py::arg("t"))
      .def(
          "velocity",
          [](const P& p, const py::object& t) {
            return sample(t, {}, [&](double ti, double* d) { *d = p.evaluate(ti).velocity; });
          },
          py::arg("t"))
      .def(
          "acceleration",
          [](const P& p, const py::object& t) {
            return sample(t, {}, [&](double ti, double* d) { *d = p.evaluate(ti).acceleration; });
          },
          py::arg("t"))
      .def(
          "jerk",
          [](const P& p, const py::object& t) {
            return sample(t, {}, [&](double ti, double* d) { *d = p.evaluate(ti).jerk; });
          },
          py::arg("t"));

  py::class_<mo::Motion> motion(
      m, "Motion",
      "A planned point-to-point motion. Times are from its start; outside [0, duration] the pose "
      "is held and derivatives are 0; a NaN time raises ValueError.");
  motion.def_property_readonly("kind", [](const mo::Motion& x) { return mo::to_string(x.kind()); })
      .def_property_readonly("duration", &mo::Motion::duration)
      .def_property_readonly("screw", [](const mo::Motion& x) { return x.screw(); })
      .def_property_readonly(
          "profile", [](const mo::Motion& x) { return x.profile(); },
          "The rest-to-rest 1-DoF profile (zero length for a motion planned from a moving state).")
      .def_property_readonly(
          "switch_times",
          [](const mo::Motion& x) {
            if (!x.starts_at_rest()) return x.jerk_profile().switch_times();
            const auto s = x.profile().switch_times();
            return std::vector<double>(s.begin(), s.end());
          },
          "Times (s) where the jerk of the path coordinate switches, from 0 to duration.")
      .def_property_readonly(
          "twist_log", [](const mo::Motion& x) { return x.path().twist; },
          "log(H_end H_start^-1) = [theta w-hat; v] (the path's twist).")
      .def_property_readonly(
          "direction", [](const mo::Motion& x) { return x.path().direction; }, "Unit direction of a linear motion.")
      .def_property_readonly(
          "length", [](const mo::Motion& x) { return x.path().length; }, "Length of a linear motion (m).")
      .def_property_readonly(
          "profile_limits",
          [](const mo::Motion& x) {
            const auto& p = x.profile_limits();
            return py::make_tuple(p.velocity, p.acceleration, p.jerk);
          },
          "(V, A, J) given to the 1-DoF profile (before its sqrt(J V) clamp).")
      .def_property_readonly(
          "limits_searched", [](const mo::Motion& x) { return x.profile_limits().searched; },
          "True when a screw's greedy limits were not provably within 1e-4 of optimal and a search ran.")
      .def_property_readonly(
          "duration_lower_bound",
          [](const mo::Motion& x) {
            if (x.kind() != mo::MotionKind::Screw) return x.duration();
            return x.starts_at_rest() ? x.profile_limits().duration_lower_bound : 0.0;
          },
          "No profile within the limits is faster (screws: centripetal terms dropped, 0 when planned from a "
          "moving state; otherwise the duration itself, which is time-optimal).")
      .def_property_readonly("start_pose", &mo::Motion::start_pose)
      .def_property_readonly("end_pose", &mo::Motion::end_pose)
      .def_property_readonly("limits", &mo::Motion::limits, "The MotionLimits it was planned under.")
      .def_property_readonly(
          "starts_at_rest", &mo::Motion::starts_at_rest,
          "False for a motion planned from a moving state (stop_at, replan, plan_motion(twist=...)).")
      .def(
          "stop_at", [](const mo::Motion& m, double t) { return m.stop_at(t); }, py::arg("t"),
          "The shortest jerk-limited stop from the state at time t (clamped to [0, duration]), on this path "
          "under this motion's bounds. Its time 0 is this motion's time t.")
      .def(
          "replan",
          [](const mo::Motion& m, double t, const py::object& H_goal) {
            return m.replan(t, pose_arg(H_goal, "H_goal"));
          },
          py::arg("t"), py::arg("H_goal"),
          "Re-plan from the state at time t to H_goal under the same limits (plan_motion with twist and "
          "acceleration): H_goal must lie on this motion's screw path, ahead or behind.");
  bind_sampling<mo::Motion>(motion);

  m.def(
      "plan_motion",
      [](const py::object& H_start, const py::object& H_end, const mo::MotionLimits& limits, const py::object& twist,
         const py::object& acceleration) {
        const Eigen::Matrix4d A = pose_arg(H_start, "H_start"), B = pose_arg(H_end, "H_end");
        if (twist.is_none() && acceleration.is_none()) return mo::Motion(A, B, limits);
        const geometry::Vector6d tw = twist.is_none() ? geometry::Vector6d::Zero() : vector_of<6>(twist, "twist");
        const geometry::Vector6d acc =
            acceleration.is_none() ? geometry::Vector6d::Zero() : vector_of<6>(acceleration, "acceleration");
        return mo::Motion::from_state(A, B, limits, tw, acc);
      },
      py::arg("H_start"), py::arg("H_end"), py::arg("limits"), py::kw_only(), py::arg("twist") = py::none(),
      py::arg("acceleration") = py::none(),
      "Plan the motion from H_start to H_end (4x4, metres) under limits, starting at rest or, with twist "
      "and acceleration ([angular; linear of the origin], world frame), from that moving state along the "
      "screw path from H_start to H_end (ValueError naming the argument when the state leaves it).");

  py::class_<mo::JerkProfile> jp(m, "JerkProfile",
                                 "A 1-DoF profile of constant-jerk segments from a state (p0, v0, a0): see "
                                 "plan_profile_to_rest and plan_profile_stop. Times are clamped to [0, duration].");
  jp.def_property_readonly("duration", &mo::JerkProfile::duration)
      .def_property_readonly("switch_times", &mo::JerkProfile::switch_times)
      .def_property_readonly("jerks", [](const mo::JerkProfile& p) {
        std::vector<double> j;
        for (const auto& s : p.segments()) j.push_back(s.jerk);
        return j;
      });
  using JP = mo::JerkProfile;
  jp.def(
        "position",
        [](const JP& p, const py::object& t) {
          return sample(t, {}, [&](double ti, double* d) { *d = p.evaluate(ti).position; });
        },
        py::arg("t"))
      .def(
          "velocity",
          [](const JP& p, const py::object& t) {
            return sample(t, {}, [&](double ti, double* d) { *d = p.evaluate(ti).velocity; });
          },
          py::arg("t"))
      .def(
          "acceleration",
          [](const JP& p, const py::object& t) {
            return sample(t, {}, [&](double ti, double* d) { *d = p.evaluate(ti).acceleration; });
          },
          py::arg("t"))
      .def(
          "jerk",
          [](const JP& p, const py::object& t) {
            return sample(t, {}, [&](double ti, double* d) { *d = p.evaluate(ti).jerk; });
          },
          py::arg("t"));
  m.def(
      "plan_profile_to_rest",
      [](double p0, double v0, double a0, double target, double v_max, double a_max, double j_max) {
        return mo::plan_to_rest(p0, v0, a0, target, {v_max, a_max, j_max});
      },
      py::arg("p0"), py::arg("v0"), py::arg("a0"), py::arg("target"), py::arg("v_max"), py::arg("a_max"),
      py::arg("j_max"),
      "Time-optimal jerk-limited profile from (p0, v0, a0) to target at rest under |v| <= v_max, "
      "|a| <= a_max, |j| <= j_max.");
  m.def(
      "plan_profile_stop",
      [](double p0, double v0, double a0, double v_max, double a_max, double j_max) {
        return mo::plan_stop(p0, v0, a0, {v_max, a_max, j_max});
      },
      py::arg("p0"), py::arg("v0"), py::arg("a0"), py::arg("v_max"), py::arg("a_max"), py::arg("j_max"),
      "Shortest jerk-limited stop from (p0, v0, a0) under the same bounds.");

  py::class_<mo::MotionSequence> seq(m, "MotionSequence",
                                     "Motions through a list of poses with rests between them (report "
                                     "appendix A, start times by eq. 5.6).");
  seq.def(py::init([](const py::object& poses, const py::object& limits, const py::object& rest, double start_time) {
            std::vector<Eigen::Matrix4d> H;
            if (!py::isinstance<py::sequence>(poses) && !py::isinstance<py::array>(poses)) {
              throw std::invalid_argument("poses: expected a sequence of 4x4 matrices");
            }
            std::size_t i = 0;
            for (const py::handle& p : poses) H.push_back(pose_arg(p, "poses[" + std::to_string(i++) + "]"));
            std::vector<mo::MotionLimits> L;
            if (py::isinstance<mo::MotionLimits>(limits)) {
              L.push_back(limits.cast<mo::MotionLimits>());
            } else {
              if (!py::isinstance<py::sequence>(limits)) {
                throw std::invalid_argument("limits: expected a MotionLimits or a list of them");
              }
              for (const py::handle& l : limits) {
                if (!py::isinstance<mo::MotionLimits>(l))
                  throw std::invalid_argument("limits: every item must be a MotionLimits");
                L.push_back(l.cast<mo::MotionLimits>());
              }
            }
            const Array r = as_array(rest, "rest");
            if (r.ndim() > 1)
              throw std::invalid_argument("rest: expected a float or a 1-D sequence, got " + describe(r));
            std::vector<double> R(r.data(), r.data() + r.size());
            return mo::MotionSequence(H, L, R, start_time);
          }),
          py::arg("poses"), py::arg("limits"), py::arg("rest") = 2.0, py::arg("start_time") = 0.0)
      .def_property_readonly("motions", &mo::MotionSequence::motions)
      .def_property_readonly("start_times", &mo::MotionSequence::start_times)
      .def_property_readonly("start_time", &mo::MotionSequence::start_time)
      .def_property_readonly("end_time", &mo::MotionSequence::end_time)
      .def_property_readonly("duration", &mo::MotionSequence::duration);
  bind_sampling<mo::MotionSequence>(seq);

  // Timing loops in C++ for tests/benchmarks/bench_motion.py (no Python overhead inside).
  m.def(
      "benchmark_motion",
      [](const py::object& H_start, const py::object& H_end, const mo::MotionLimits& limits, int plans, int samples) {
        const Eigen::Matrix4d A = pose_arg(H_start, "H_start"), B = pose_arg(H_end, "H_end");
        using clock = std::chrono::steady_clock;
        double sink = 0.0, plan_ns = 0.0, sample_ns = 0.0, pose_ns = 0.0;
        {
          py::gil_scoped_release release;
          const auto t0 = clock::now();
          for (int i = 0; i < plans; ++i) sink += mo::Motion(A, B, limits).duration();
          const auto t1 = clock::now();
          const mo::Motion motion(A, B, limits);
          const double T = motion.duration();
          const double dt = samples > 1 ? T / (samples - 1) : 0.0;
          const auto t2 = clock::now();
          for (int i = 0; i < samples; ++i) sink += motion.sample(i * dt).jerk[5];
          const auto t3 = clock::now();
          for (int i = 0; i < samples; ++i) sink += motion.pose(i * dt)(0, 3);
          const auto t4 = clock::now();
          plan_ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / std::max(plans, 1);
          sample_ns = std::chrono::duration<double, std::nano>(t3 - t2).count() / std::max(samples, 1);
          pose_ns = std::chrono::duration<double, std::nano>(t4 - t3).count() / std::max(samples, 1);
        }
        py::dict out;
        out["plan_ns"] = plan_ns;
        out["setpoint_ns"] = sample_ns;
        out["pose_ns"] = pose_ns;
        out["checksum"] = sink;
        return out;
      },
      py::arg("H_start"), py::arg("H_end"), py::arg("limits"), py::arg("plans") = 100000, py::arg("samples") = 1000000,
      "Time planning (ns per Motion) and sampling (ns per full set-point: pose, twist, "
      "acceleration, jerk; and per pose only) in C++.");
  m.def(
      "benchmark_profile",
      [](double D, double V, double A, double J, int iterations) {
        using clock = std::chrono::steady_clock;
        double sink = 0.0, ns = 0.0;
        {
          py::gil_scoped_release release;
          const auto t0 = clock::now();
          for (int i = 0; i < iterations; ++i)
            sink += mo::SoftMotionProfile(D * (1.0 + 1e-9 * (i & 7)), V, A, J).duration();
          ns = std::chrono::duration<double, std::nano>(clock::now() - t0).count() / std::max(iterations, 1);
        }
        return py::make_tuple(ns, sink);
      },
      py::arg("distance"), py::arg("v_max"), py::arg("a_max"), py::arg("j_max"), py::arg("iterations") = 1000000,
      "Time constructing a SoftMotionProfile in C++ (ns per profile).");
}
}  // namespace posemotion::bindings
