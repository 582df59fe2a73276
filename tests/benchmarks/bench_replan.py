"""Benchmark of re-planning from a moving state against stop-and-go. Prints a table.

Random motions (linear, pure rotation, screw; the report's limits scaled at random, norm
or per axis; the limited point the origin or up to 0.3 m away) are interrupted at a random
time t by a new goal, one of:

* ``same``: the goal again (the plan is unchanged; re-planning must not lose time);
* ``ahead``: a goal further along the same path (a refined pose estimate along the
  approach);
* ``behind``: a goal back along the path (the estimate moved towards the start);
* ``near``: a goal within 10 % of the path length of the old one, on the path.

Re-planning is ``Motion.replan(t, H_goal)``: from the moving state, on the path, continuous
in pose, twist and acceleration. Stop-and-go is ``Motion.stop_at(t)`` (the shortest
jerk-limited stop) followed by a fresh rest-to-rest ``plan_motion`` from where it stopped.
Both are under the same limits; the table gives the time from t to arriving at the goal
(median over the cases), the time saved by re-planning (median, 10th and 90th percentile,
and as a share of stop-and-go), the shares of cases where re-planning is faster and where it
is slower (by more than 1 ns), the least saving, and the planning time of one call from
Python (median). Re-planning can be slower on a screw (or a rotation limited at a point off
its axis): it keeps bounds under which the moving state is safe, which may be slower than
the bounds a fresh plan picks for the remaining distance after a full stop.

Usage: .venv/bin/python tests/benchmarks/bench_replan.py [--cases N] [--seed S]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import posemotion as pm
from posemotion.geometry import rodrigues

KINDS = ("linear", "rotation", "screw")
GOALS = ("same", "ahead", "behind", "near")


def random_limits(rng: np.random.Generator, point: np.ndarray | None) -> pm.MotionLimits:
    s = 10.0 ** rng.uniform(-0.5, 0.5)

    def lim(x: float) -> float | list[float]:
        return x if rng.random() < 0.5 else list(x * 10.0 ** rng.uniform(0, 0.5, 3))

    return pm.MotionLimits(
        linear_velocity=lim(0.2 * s),
        linear_acceleration=lim(0.5 * s),
        linear_jerk=lim(2.0 * s),
        angular_velocity=lim(1.0 * s),
        angular_acceleration=lim(2.0 * s),
        angular_jerk=lim(10.0 * s),
        point=point,
    )


def random_motion(rng: np.random.Generator, kind: str):
    H_B = np.eye(4)
    u = rng.normal(size=3)
    H_B[:3, :3] = rodrigues(u / np.linalg.norm(u), rng.uniform(0, np.pi))
    H_B[:3, 3] = rng.uniform(-0.5, 0.5, 3)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    H_E = H_B.copy()
    if kind != "linear":
        H_E[:3, :3] = rodrigues(axis, rng.uniform(0.3, 2.5)) @ H_B[:3, :3]
    if kind != "rotation":
        d = rng.normal(size=3)
        H_E[:3, 3] += rng.uniform(0.05, 0.6) * d / np.linalg.norm(d)
    point = None if rng.random() < 0.5 else rng.uniform(-0.3, 0.3, 3)
    return pm.plan_motion(H_B, H_E, random_limits(rng, point))


def goal_on_path(motion, q_now: float, q_end: float, which: str, rng: np.random.Generator) -> np.ndarray:
    """A pose of the motion's path at a coordinate chosen by `which` (screws: within pi of
    the current angle, so the path from the current pose to it is this screw)."""
    if which == "same":
        return motion.end_pose
    span = q_end if motion.kind == "linear" else min(q_end, 0.9 * np.pi)
    if which == "ahead":
        q = q_end + rng.uniform(0.05, 0.5) * span
    elif which == "behind":
        q = q_now - rng.uniform(0.05, 0.5) * span
    else:
        q = q_end + rng.uniform(-0.1, 0.1) * span
    if motion.kind != "linear":
        q = float(np.clip(q, q_now - 0.95 * np.pi, q_now + 0.95 * np.pi))
    # Pose at path coordinate q: linear p_B + q u; otherwise the screw H(q) = exp(q xi) H_B.
    H_B = motion.start_pose
    xi = motion.twist_log
    scale = motion.length if motion.kind == "linear" else motion.screw.angle
    return pm.geometry.se3_exp(xi * (q / scale)) @ H_B


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=2000, help="cases per motion kind and goal")
    ap.add_argument("--seed", type=int, default=20261216)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    rows = []
    for kind in KINDS:
        for which in GOALS:
            replan_t, stopgo_t, plan_us, stop_us = [], [], [], []
            while len(replan_t) < args.cases:
                motion = random_motion(rng, kind)
                if motion.kind != kind:
                    continue
                t = rng.uniform(0.05, 0.95) * motion.duration
                q_end = motion.length if kind == "linear" else motion.screw.angle
                # Current coordinate: where the motion is at t (distance from its start).
                p_t = motion.pose(t)
                if kind == "linear":
                    q_now = float(np.dot(p_t[:3, 3] - motion.start_pose[:3, 3], motion.direction))
                else:
                    q_now = float(
                        np.dot(pm.geometry.so3_log(p_t[:3, :3] @ motion.start_pose[:3, :3].T), motion.screw.axis)
                    )
                H_goal = goal_on_path(motion, q_now, q_end, which, rng)
                t0 = time.perf_counter()
                new = motion.replan(t, H_goal)
                t1 = time.perf_counter()
                stop = motion.stop_at(t)
                go = pm.plan_motion(stop.end_pose, H_goal, motion.limits)
                t2 = time.perf_counter()
                replan_t.append(new.duration)
                stopgo_t.append(stop.duration + go.duration)
                plan_us.append((t1 - t0) * 1e6)
                stop_us.append((t2 - t1) * 1e6)
            r, s = np.array(replan_t), np.array(stopgo_t)
            saved = s - r
            rows.append(
                (
                    kind,
                    which,
                    len(r),
                    np.median(s),
                    np.median(r),
                    np.median(saved),
                    np.percentile(saved, 10),
                    np.percentile(saved, 90),
                    100 * np.median(saved / s),
                    100 * np.mean(saved > 1e-9),
                    100 * np.mean(saved < -1e-9),
                    np.min(saved),
                    np.median(plan_us),
                    np.median(stop_us),
                )
            )
    head = (
        f"{'kind':9s} {'goal':7s} {'cases':>6s} {'stop+go s':>10s} {'replan s':>9s} {'saved s':>8s} "
        f"{'p10':>7s} {'p90':>7s} {'saved %':>8s} {'faster %':>9s} {'slower %':>9s} {'min saved':>10s} "
        f"{'replan us':>10s} {'stop+go us':>11s}"
    )
    print("Re-planning from a moving state vs stop-and-go (times from the moment of the new goal to arrival)")
    print(head)
    print("-" * len(head))
    for k, w, n, s, r, sv, p10, p90, pct, faster, slower, mn, pu, su in rows:
        print(
            f"{k:9s} {w:7s} {n:6d} {s:10.3f} {r:9.3f} {sv:8.3f} {p10:7.3f} {p90:7.3f} {pct:8.1f} {faster:9.1f} "
            f"{slower:9.1f} {mn:10.2e} {pu:10.1f} {su:11.1f}"
        )


if __name__ == "__main__":
    main()
