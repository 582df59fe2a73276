"""Inverse kinematics of the Franka Panda (posemotion.arm) on random reachable poses.

Each pose is the forward kinematics of joint angles drawn uniformly within the limits, so a
solution exists; the solver starts from the Panda's default posture (the SRDF's) and from
another random posture, and must reach 1e-6 m and 1e-6 rad within its restarts. A failure
is a result, never an exception: the table counts both. Acceptance: >= 99.5 % solved, the
worst error of a solved pose <= 1e-6 m and 1e-6 rad.

    python tests/benchmarks/bench_arm_ik.py [--poses 10000] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from posemotion import arm as pm_arm


def run(panda, Hs, seeds, label):
    t0 = time.perf_counter()
    results = [panda.ik(H, q) for H, q in zip(Hs, seeds)]
    dt = time.perf_counter() - t0
    ok = np.array([r.success for r in results])
    pos = np.array([r.position_error for r in results])
    rot = np.array([r.rotation_error for r in results])
    its = np.array([r.iterations for r in results])
    restarts = np.array([r.restarts for r in results])
    inside = all(
        np.all(r.q >= panda.limits.lower - 1e-12) and np.all(r.q <= panda.limits.upper + 1e-12) for r in results
    )
    return {
        "label": label,
        "solved": ok.mean(),
        "failed": int((~ok).sum()),
        "pos": pos[ok].max() if ok.any() else np.nan,
        "rot": rot[ok].max() if ok.any() else np.nan,
        "pos50": np.median(pos[ok]) if ok.any() else np.nan,
        "rot50": np.median(rot[ok]) if ok.any() else np.nan,
        "its": np.median(its),
        "its99": np.percentile(its, 99),
        "restarted": (restarts > 0).mean(),
        "ms": 1e3 * dt / len(Hs),
        "inside": inside,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    panda = pm_arm.load("panda")
    rng = np.random.default_rng(a.seed)
    q_true = panda.random_q(rng, a.poses)
    Hs = [panda.fk(q) for q in q_true]
    rows = [
        run(panda, Hs, [None] * len(Hs), "default posture"),
        run(panda, Hs, panda.random_q(rng, a.poses), "random posture"),
    ]
    print(f"Panda IK, {a.poses} random reachable poses (FK of random q within the limits), seed {a.seed}")
    print(
        f"{'seed':16s} {'solved':>8s} {'failed':>6s} {'max pos err m':>13s} {'max rot err rad':>15s} "
        f"{'median pos m':>12s} {'median rot rad':>14s} "
        f"{'median it':>9s} {'p99 it':>6s} {'restarted':>9s} {'ms/pose':>7s} {'in limits':>9s}"
    )
    for r in rows:
        print(
            f"{r['label']:16s} {r['solved']:8.2%} {r['failed']:6d} {r['pos']:13.2e} {r['rot']:15.2e} "
            f"{r['pos50']:12.2e} {r['rot50']:14.2e} "
            f"{r['its']:9.0f} {r['its99']:6.0f} {r['restarted']:9.1%} {r['ms']:7.2f} {str(r['inside']):>9s}"
        )
    good = all(r["solved"] >= 0.995 and r["pos"] <= 1e-6 and r["rot"] <= 1e-6 for r in rows)
    print("acceptance (>= 99.5 % solved, error <= 1e-6 m and 1e-6 rad):", "met" if good else "NOT met")


if __name__ == "__main__":
    main()
