"""Benchmark of the motion set-point generator (issue 3). Prints a table:

* C++ time to plan one motion (linear, pure rotation, screw with and without binding
  helix bounds) and one 1-DoF profile, timed by loops inside C++ (_core.benchmark_*);
* set-points per second in C++ (full set-point: pose, twist, acceleration, jerk; and pose
  only) and through the vectorised Python calls;
* the same 1-DoF rest-to-rest problem solved by Ruckig (PyPI `ruckig`, Python binding),
  beside posemotion's Python call, with the ratio;
* optionally (--property-cases N, default 1e7) the C++ randomized property test at size N
  (needs build/cpp/tests/cpp/test_motion from `make test-cpp`);
* when built, the C++ planning benchmark bench_motion_plan (CPU time, fast screw search
  against the first planner's nested golden search, random searched screws; build with
  cmake -B build/bench -DPOSEMOTION_BUILD_BENCHMARKS=ON, target bench_motion_plan).

Planning times here are wall-clock loops inside C++, the minimum over --repeats runs (the
machine may be shared; bench_motion_plan reports CPU time).

Usage: .venv/bin/python tests/benchmarks/bench_motion.py [--property-cases N] [--quick]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import time
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion import _core
from posemotion.motion.tasks import BOTTLE_POSES as P

ROOT = Path(__file__).resolve().parents[2]


def limits(v=0.2, w=1.0, a=0.5, j=2.0, aw=2.0, jw=10.0):
    return pm.MotionLimits(
        linear_velocity=v,
        linear_acceleration=a,
        linear_jerk=j,
        angular_velocity=w,
        angular_acceleration=aw,
        angular_jerk=jw,
    )


def per_call(fn, n):
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--property-cases", type=int, default=10_000_000)
    ap.add_argument("--quick", action="store_true", help="fewer iterations")
    ap.add_argument("--repeats", type=int, default=5, help="planning timings: minimum over this many runs")
    args = ap.parse_args()
    k = 10 if args.quick else 1
    rows = []

    cases = {
        "linear (H3->H4)": ("H3", "H4", limits()),
        "pure rotation (H4->H5)": ("H4", "H5", limits()),
        "screw, helix bounds slack (H0->H1)": ("H0", "H1", limits(a=50, j=200)),
        "screw, helix bounds binding (H0->H1)": ("H0", "H1", limits()),
    }
    for name, (a, b, lim) in cases.items():
        plan_ns = min(
            _core.benchmark_motion(P[a], P[b], lim, plans=100_000 // k, samples=10)["plan_ns"]
            for _ in range(max(1, args.repeats))
        )
        rows.append(
            (
                f"plan one motion, C++: {name}",
                f"{plan_ns / 1e3:.3f} us",
                f"target < 2 us (min of {max(1, args.repeats)} runs)",
            )
        )

    r = _core.benchmark_motion(P["H0"], P["H1"], limits(), plans=1, samples=4_000_000 // k)
    rows.append(
        (
            "set-points/s, C++, full (pose+twist+acc+jerk), screw",
            f"{1e9 / r['setpoint_ns']:.3g} /s",
            f"{r['setpoint_ns']:.1f} ns each; target > 2e7",
        )
    )
    rows.append(("set-points/s, C++, pose only, screw", f"{1e9 / r['pose_ns']:.3g} /s", f"{r['pose_ns']:.1f} ns each"))

    m = pm.plan_motion(P["H0"], P["H1"], limits())
    t = np.linspace(0, m.duration, 1_000_000 // k)
    dt = per_call(lambda: m.pose(t), 3) / t.size
    rows.append(("set-points/s, Python vectorised m.pose(t), N=1e6", f"{1 / dt:.3g} /s", f"{dt * 1e9:.1f} ns each"))
    t_small = np.linspace(0, m.duration, 10_000)
    dt = per_call(lambda: m.pose(t_small), 300 // k) / t_small.size
    rows.append(("set-points/s, Python vectorised m.pose(t), N=1e4", f"{1 / dt:.3g} /s", f"{dt * 1e9:.1f} ns each"))
    dt = per_call(lambda: m.sample(t_small), 300 // k) / t_small.size
    rows.append(
        ("set-points/s, Python vectorised m.sample(t) (all four), N=1e4", f"{1 / dt:.3g} /s", f"{dt * 1e9:.1f} ns each")
    )
    dt = per_call(lambda: m.sample(t), 3) / t.size
    rows.append(
        ("set-points/s, Python vectorised m.sample(t) (all four), N=1e6", f"{1 / dt:.3g} /s", f"{dt * 1e9:.1f} ns each")
    )
    dt = per_call(lambda: m.pose(0.7), 100_000 // k)
    rows.append(("Python scalar call m.pose(0.7)", f"{dt * 1e6:.2f} us", "per call (Python overhead)"))

    D, V, A, J = 0.6, 0.3077, 1.2, 15.0  # motion 1's angle-like 1-DoF problem
    ns, _ = _core.benchmark_profile(D, V, A, J, iterations=2_000_000 // k)
    rows.append(("1-DoF profile, C++ (posemotion)", f"{ns:.1f} ns", ""))
    py_ours = per_call(lambda: pm.SoftMotionProfile(D, V, A, J).duration, 100_000 // k)
    try:
        import ruckig

        otg, inp, traj = ruckig.Ruckig(1), ruckig.InputParameter(1), ruckig.Trajectory(1)
        inp.current_position, inp.target_position = [0.0], [D]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [V], [A], [J]
        otg.calculate(inp, traj)
        assert abs(traj.duration - pm.SoftMotionProfile(D, V, A, J).duration) < 1e-9 * traj.duration
        py_ruckig = per_call(lambda: otg.calculate(inp, traj), 100_000 // k)
        rows.append(
            (
                "1-DoF profile via Python: posemotion | Ruckig",
                f"{py_ours * 1e6:.2f} us | {py_ruckig * 1e6:.2f} us",
                f"ratio Ruckig/posemotion {py_ruckig / py_ours:.2f}",
            )
        )
        rows.append(
            (
                "1-DoF profile: posemotion C++ vs Ruckig (Python call)",
                f"{ns:.1f} ns | {py_ruckig * 1e9:.0f} ns",
                "Ruckig's C++ alone not timed here (its docs: ~1 us)",
            )
        )
    except ImportError:
        rows.append(("Ruckig", "not installed", "pip install ruckig"))

    rows.append(
        (
            "machine load average (1 min) during the run",
            f"{os.getloadavg()[0]:.2f}",
            f"{os.cpu_count()} cores; timings scale with contention",
        )
    )
    width = max(len(r[0]) for r in rows)
    print(f"{'measurement':<{width}} | {'value':>22} | note")
    print("-" * (width + 50))
    for name, value, note in rows:
        print(f"{name:<{width}} | {value:>22} | {note}")

    plan_exe = ROOT / "build" / "bench" / "tests" / "benchmarks" / "bench_motion_plan"
    if plan_exe.exists():
        out = subprocess.run([str(plan_exe)], capture_output=True, text=True)
        print(f"\n{plan_exe.name} (C++, CPU time):\n{out.stdout}")
    else:
        print(f"\n{plan_exe.name} not built (cmake -B build/bench -DPOSEMOTION_BUILD_BENCHMARKS=ON)")

    if args.property_cases > 0:
        exe = ROOT / "build" / "cpp" / "tests" / "cpp" / "test_motion"
        if not exe.exists():
            print(f"\nproperty test skipped: {exe} not built (make test-cpp)")
            return
        env = dict(os.environ, POSEMOTION_PROPERTY_CASES=str(args.property_cases))
        t0 = time.perf_counter()
        out = subprocess.run([str(exe), "--gtest_filter=MotionProperty*"], env=env, capture_output=True, text=True)
        took = time.perf_counter() - t0
        summary = [
            line
            for line in out.stdout.splitlines()
            if line.startswith("[property]") or "PASSED" in line or "FAILED" in line
        ]
        print(f"\nC++ property test, {args.property_cases:.0e} cases, {took:.0f} s:")
        print("\n".join(summary))


if __name__ == "__main__":
    main()
