"""ICP benchmark: posemotion vs PCL, Open3D and small_gicp on the same inputs.

Prints (1) milliseconds per registration at ~5k and ~40k points (the full bunny scans),
1 and 2 threads, every library running exactly ITER iterations (convergence tests
disabled), with ratios to posemotion, for point-to-plane and for generalized ICP (GICP:
posemotion method="gicp" vs small_gicp GICP, both estimating the covariances of both
clouds from 20 neighbours inside the timed call); (2) the accuracy from 5 starts 10 deg /
1 cm away from the bun.conf pose (convergence tests on, 50 iterations at most); (3) the
same on PCL's bun0/bun4 pair, and GICP on it for a sweep of covariance neighbourhoods.

    .venv/bin/python tests/benchmarks/bench_icp.py          # needs: pip install ".[bench]"

PCL runs in tests/benchmarks/bench_icp_pcl (built on first use, single-threaded);
Open3D's thread count is set by OMP_NUM_THREADS, so each thread count runs in its own
process (this script re-invokes itself with --threads).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

ITER = 30
DIST = 0.01
STARTS = 5
SIZES = {"5k": 0.0025, "40k": 0.0}


def measure(threads: int) -> dict:
    os.environ["OMP_NUM_THREADS"] = str(threads)
    import icp_bench_common as c
    import numpy as np

    rows = {}
    for name, voxel in SIZES.items():
        src, tgt, tn, sn, T_gt = c.bunny_pair(voxel)
        inits = c.perturbations(T_gt, src, np.radians(10), 0.01, STARTS, seed=1)
        row = {"points": f"{len(src)}/{len(tgt)}"}
        c.run_posemotion(src, tgt, tn, inits[:1], ITER, DIST, threads, tol=0.0)  # warm-up
        pm_ms = [ms for _, ms in c.run_posemotion(src, tgt, tn, inits * 2, ITER, DIST, threads, tol=0.0)]
        row["posemotion"], row["posemotion_min"] = float(np.median(pm_ms)), float(np.min(pm_ms))
        if threads == 1:
            row["PCL"] = np.median([ms for _, ms in c.run_pcl(src, sn, tgt, tn, inits, ITER, DIST, eps=0.0)])
        if c.open3d_available():
            row["Open3D"] = np.median([ms for _, ms in c.run_open3d(src, tgt, tn, inits, ITER, DIST, converge=False)])
        if c.small_gicp_available():
            row["small_gicp"] = np.median(
                [ms for _, ms in c.run_small_gicp(src, tgt, inits, ITER, DIST, threads, converge=False)]
            )
        c.run_posemotion(src, tgt, None, inits[:1], ITER, DIST, threads, tol=0.0, method="gicp")  # warm-up
        cpu0 = time.process_time()  # CPU time of all threads of this process: the work, not the wait
        g_ms = [
            ms for _, ms in c.run_posemotion(src, tgt, None, inits * 2, ITER, DIST, threads, tol=0.0, method="gicp")
        ]
        row["pm_gicp_cpu"] = 1000 * (time.process_time() - cpu0) / len(g_ms)
        row["pm_gicp"], row["pm_gicp_min"] = float(np.median(g_ms)), float(np.min(g_ms))
        if c.small_gicp_available():
            cpu0 = time.process_time()
            sg = [ms for _, ms in c.run_small_gicp_gicp(src, tgt, inits * 2, ITER, DIST, threads, converge=False)]
            row["sg_gicp_cpu"] = 1000 * (time.process_time() - cpu0) / len(sg)
            row["sg_gicp"], row["sg_gicp_min"] = float(np.median(sg)), float(np.min(sg))
        rows[name] = row
    return rows


def accuracy() -> list:
    import icp_bench_common as c
    import numpy as np

    src, tgt, tn, sn, T_gt = c.bunny_pair(0.0)
    inits = c.perturbations(T_gt, src, np.radians(10), 0.01, STARTS, seed=2)
    runs = {
        "posemotion point_to_plane": c.run_posemotion(src, tgt, tn, inits, 50, DIST, 1),
        "posemotion symmetric": c.run_posemotion(src, tgt, tn, inits, 50, DIST, 1, method="symmetric", sn=sn),
        "PCL IterativeClosestPointWithNormals": c.run_pcl(src, sn, tgt, tn, inits, 50, DIST),
        "PCL IterativeClosestPoint": c.run_pcl(src, sn, tgt, tn, inits, 50, DIST, method="point_to_point"),
    }
    if c.open3d_available():
        runs["Open3D point-to-plane"] = c.run_open3d(src, tgt, tn, inits, 50, DIST)
    if c.small_gicp_available():
        runs["small_gicp PLANE_ICP"] = c.run_small_gicp(src, tgt, inits, 50, DIST, 1)
    runs["posemotion gicp (k=20)"] = c.run_posemotion(src, tgt, None, inits, 50, DIST, 1, method="gicp")
    if c.small_gicp_available():
        runs["small_gicp GICP (k=20)"] = c.run_small_gicp_gicp(src, tgt, inits, 50, DIST, 1)
    out = []
    for name, res in runs.items():
        errs = [c.pose_error(T, T_gt) for T, _ in res]
        out.append(
            (name, max(e[0] for e in errs), 1000 * max(e[1] for e in errs), float(np.median([ms for _, ms in res])))
        )
    return out


def pcl_pair() -> list:
    """bun0 -> bun4 (PCL's ~400-point pair): worst error over 5 starts against the file's
    matrix (T_bun4_bun0) and against the bun.conf pose T_bun045_bun000 (bun0 and bun4 are
    subsamples of bun000 and bun045 in their scan frames)."""
    import icp_bench_common as c
    import numpy as np

    import posemotion as pm

    b0 = pm.read_point_cloud(str(c.DATA / "bun0.pcd")).points
    b4 = pm.read_point_cloud(str(c.DATA / "bun4.pcd")).points
    T_file = np.loadtxt(c.DATA / "bun0_to_bun4_groundtruth.txt")
    T_conf = np.linalg.inv(c.T_common_scan("bun045.ply")) @ c.T_common_scan("bun000.ply")
    sn, tn = pm.estimate_normals(b0, 10), pm.estimate_normals(b4, 10)
    inits = c.perturbations(T_file, b0, np.radians(10), 0.01, STARTS, seed=11)
    runs = {
        "posemotion point_to_plane": c.run_posemotion(b0, b4, tn, inits, 50, DIST, 1),
        "posemotion symmetric": c.run_posemotion(b0, b4, tn, inits, 50, DIST, 1, method="symmetric", sn=sn),
        "PCL IterativeClosestPointWithNormals": c.run_pcl(b0, sn, b4, tn, inits, 50, DIST),
        "PCL ICPWithNormals symmetric": c.run_pcl(b0, sn, b4, tn, inits, 50, DIST, method="symmetric"),
        "PCL IterativeClosestPoint": c.run_pcl(b0, sn, b4, tn, inits, 50, DIST, method="point_to_point"),
    }
    if c.open3d_available():
        runs["Open3D point-to-plane"] = c.run_open3d(b0, b4, tn, inits, 50, DIST)
    # The acceptance configuration of tests/cpp/icp/test_bunny_icp.cpp: k = 5, tight tolerances.
    runs["posemotion gicp (k=5)"] = c.run_posemotion(
        b0, b4, None, inits, 100, DIST, 1, tol=1e-8, method="gicp", covariance_neighbours=5
    )
    if c.small_gicp_available():
        runs["small_gicp GICP (k=5)"] = c.run_small_gicp_gicp(b0, b4, inits, 100, DIST, 1, k=5, tol=1e-8)
    out = []
    for name, res in runs.items():
        ec = [c.pose_error(T, T_conf) for T, _ in res]
        ef = [c.pose_error(T, T_file) for T, _ in res]
        out.append(
            (
                name,
                max(e[0] for e in ec),
                1000 * max(e[1] for e in ec),
                max(e[0] for e in ef),
                1000 * max(e[1] for e in ef),
            )
        )
    return out


def gicp_neighbourhood_sweep() -> list:
    """bun0 -> bun4 GICP for covariance neighbourhoods k: worst error vs bun.conf over the 5
    starts, and how many of them report converged, posemotion and small_gicp."""
    import icp_bench_common as c
    import numpy as np

    import posemotion as pm

    b0 = pm.read_point_cloud(str(c.DATA / "bun0.pcd")).points
    b4 = pm.read_point_cloud(str(c.DATA / "bun4.pcd")).points
    T_file = np.loadtxt(c.DATA / "bun0_to_bun4_groundtruth.txt")
    T_conf = np.linalg.inv(c.T_common_scan("bun045.ply")) @ c.T_common_scan("bun000.ply")
    inits = c.perturbations(T_file, b0, np.radians(10), 0.01, STARTS, seed=11)
    out = []
    for k in (4, 5, 6, 7, 8, 9, 10, 12, 15, 20):
        res = [
            pm.icp(
                b0,
                b4,
                T0,
                method="gicp",
                max_iterations=100,
                max_distance=DIST,
                covariance_neighbours=k,
                rotation_tolerance=1e-8,
                translation_tolerance=1e-8,
            )
            for T0 in inits
        ]
        e = [c.pose_error(r.T_target_source, T_conf) for r in res]
        row = [k, max(x[0] for x in e), 1000 * max(x[1] for x in e), sum(r.converged for r in res)]
        if c.small_gicp_available():
            sg = c.run_small_gicp_gicp(b0, b4, inits, 100, DIST, 1, k=k, tol=1e-8)
            e = [c.pose_error(T, T_conf) for T, _ in sg]
            row += [max(x[0] for x in e), 1000 * max(x[1] for x in e)]
        out.append(row)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, help="(internal) measure with this many threads, print JSON")
    args = ap.parse_args()
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    if args.threads:
        print(json.dumps(measure(args.threads)))
        return
    os.environ["OMP_NUM_THREADS"] = "1"  # the accuracy tables below run single-threaded
    results = {}
    for t in (1, 2):
        out = subprocess.run(
            [sys.executable, __file__, "--threads", str(t)], check=True, capture_output=True, text=True
        ).stdout
        results[t] = json.loads(out.strip().splitlines()[-1])
    print(
        f"ICP timing: bun045 -> bun000, point-to-plane, {ITER} iterations each, {DIST * 100:.0f} cm cut, "
        f"median of {STARTS} starts (10 deg, 1 cm), ms per registration incl. target KD-tree build"
    )
    print(
        f"{'size':>5} {'points src/tgt':>14} {'thr':>3} {'posemotion':>10} {'PCL':>8} {'Open3D':>8} "
        f"{'small_gicp':>10} {'PCL/pm':>7} {'O3D/pm':>7} {'sg/pm':>6}"
    )
    for name in SIZES:
        pcl = results[1][name].get("PCL")
        for t in (1, 2):
            r = results[t][name]
            pm_ms = r["posemotion"]
            o3d, sg = r.get("Open3D"), r.get("small_gicp")
            f = lambda v: f"{v:8.1f}" if v is not None else f"{'n/a':>8}"
            q = lambda v: f"{v / pm_ms:7.2f}" if v is not None else f"{'n/a':>7}"
            print(
                f"{name:>5} {r['points']:>14} {t:>3} {pm_ms:10.1f} {f(pcl)} {f(o3d)} {f(sg):>10} "
                f"{q(pcl)} {q(o3d)} {q(sg)[1:]:>6}"
            )
    print("(PCL is single-threaded: its 1-thread time is repeated for the 2-thread ratio.)")
    print()
    print(
        f"GICP timing: bun045 -> bun000, {ITER} iterations each, {DIST * 100:.0f} cm cut, ms per registration "
        "incl. KD-trees and covariances of both clouds (20 neighbours); wall-clock median and fastest of 10 "
        "runs, and CPU ms (all threads of the process, mean)"
    )
    print(
        f"{'size':>5} {'points src/tgt':>14} {'thr':>3} {'pm gicp':>9} {'small_gicp':>10} {'sg/pm':>6} "
        f"{'pm fastest':>10} {'sg fastest':>10} {'sg/pm':>6} {'pm cpu':>8} {'sg cpu':>8} {'sg/pm':>6}"
    )
    for name in SIZES:
        for t in (1, 2):
            r = results[t][name]
            sg, sgm, sgc = r.get("sg_gicp"), r.get("sg_gicp_min"), r.get("sg_gicp_cpu")
            f = lambda v, w=10: f"{v:{w}.1f}" if v is not None else f"{'n/a':>{w}}"
            q = lambda a, b: f"{a / b:6.2f}" if a is not None else f"{'n/a':>6}"
            print(
                f"{name:>5} {r['points']:>14} {t:>3} {r['pm_gicp']:9.1f} {f(sg)} {q(sg, r['pm_gicp'])} "
                f"{r['pm_gicp_min']:10.1f} {f(sgm)} {q(sgm, r['pm_gicp_min'])} "
                f"{r['pm_gicp_cpu']:8.1f} {f(sgc, 8)} {q(sgc, r['pm_gicp_cpu'])}"
            )
    print(
        "posemotion fastest of 10 runs (median and fastest differ widely when other processes share the "
        "cores: every OpenMP barrier then waits for a descheduled thread): "
        + ", ".join(f"{n} {t} thr {results[t][n]['posemotion_min']:.1f} ms" for n in SIZES for t in (1, 2))
    )
    print()
    print(
        f"ICP accuracy: bun045 -> bun000 (40k points), {STARTS} starts 10 deg + 1 cm from the bun.conf pose, "
        "50 iterations at most, worst over starts, 1 thread"
    )
    print(f"{'method':<38} {'rot err deg':>11} {'trans err mm':>12} {'median ms':>10}")
    for name, rot, trans, ms in accuracy():
        print(f"{name:<38} {rot:11.3f} {trans:12.3f} {ms:10.1f}")
    print()
    print(f"PCL pair bun0 -> bun4 ({STARTS} starts 10 deg + 1 cm, normals from 10 neighbours), worst over starts")
    print(f"{'method':<38} {'vs bun.conf deg':>15} {'mm':>6} {'vs file deg':>12} {'mm':>6}")
    for name, rc, tc, rf, tf in pcl_pair():
        print(f"{name:<38} {rc:15.3f} {tc:6.3f} {rf:12.3f} {tf:6.3f}")
    print()
    print(
        f"GICP on bun0 -> bun4 by covariance neighbourhood k (epsilon 1e-3, {STARTS} starts, 100 iterations, "
        "tolerances 1e-8), worst error vs bun.conf"
    )
    print(f"{'k':>3} {'pm deg':>7} {'pm mm':>6} {'pm converged':>12} {'sg deg':>7} {'sg mm':>6}")
    for row in gicp_neighbourhood_sweep():
        sg = f"{row[4]:7.3f} {row[5]:6.3f}" if len(row) > 4 else f"{'n/a':>7} {'n/a':>6}"
        print(f"{row[0]:>3} {row[1]:7.3f} {row[2]:6.3f} {row[3]:>10d}/{STARTS} {sg}")


if __name__ == "__main__":
    main()
