"""Benchmark of the evaluation area: image reading and the point metrics.

Compares, in the same run and on the repository's real data:
* ``pm.imageio.read_color`` / ``read_depth`` against Pillow (``np.asarray(Image.open(...))``),
  checking that both return the same pixels;
* ``pm.metrics.add_s`` (k-d tree in C++) against a SciPy k-d tree
  (exact nearest neighbours) and a naive per-point NumPy loop, checking the values agree;
* ``pm.metrics.mssd`` with the eggbox's symmetries;
* ``evaluation.vsd.vsd`` (both poses rendered into the window the two poses cover) against
  the same definition on full-frame renders, on the eggbox with a depth image rendered at
  the ground truth;
* one full ``evaluate`` run on the LINEMOD-Occluded sample with the oracle estimator.

Run: ``.venv/bin/python tests/benchmarks/bench_evaluation.py`` (Pillow comes with
matplotlib; SciPy is in the ``bench`` extra and skipped when missing).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion import evaluation
from posemotion._util import subsample_evenly
from posemotion.evaluation import metrics

ROOT = Path(__file__).resolve().parents[2]
LMO = ROOT / "tests/data/lmo_sample"


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def row(name, ours, ref, ref_name, agree):
    ratio = ref / ours if ours > 0 else float("nan")
    print(f"{name:<38} {1e3 * ours:>10.2f} {1e3 * ref:>10.2f}  {ratio:>6.2f}x  {ref_name:<22} {agree}")


def main():
    print(f"{'case':<38} {'ours ms':>10} {'ref ms':>10}  {'ref/ours':>7} {'reference':<22} agree")
    try:
        from PIL import Image
    except ImportError:
        Image = None
    rgb_files = sorted((LMO / "rgb").glob("*.png"))
    if Image is not None:
        ours, a = best_of(lambda: [pm.imageio.read_color(p) for p in rgb_files], 3)
        ref, b = best_of(lambda: [np.asarray(Image.open(p).convert("RGB")) for p in rgb_files], 3)
        same = all(np.array_equal(x, y) for x, y in zip(a, b))
        row(f"read_color, {len(rgb_files)} LMO 640x480 PNGs", ours, ref, "Pillow", same)
        depth = [
            ROOT / "tests/data/linemod_rgbd_frames/0000_dep.png",
            ROOT / "python/posemotion/data/bearing_rgbd/depth0.png",
        ]
        ours, a = best_of(lambda: [pm.imageio.read_depth(p) for p in depth] * 5, 3)
        ref, b = best_of(lambda: [np.asarray(Image.open(p), dtype=np.uint16) for p in depth] * 5, 3)
        same = all(np.array_equal(x, y) for x, y in zip(a, b))
        row("read_depth, 10 x 640x480 uint16 PNGs", ours, ref, "Pillow", same)

    ds = pm.datasets.BopScene(LMO)
    frame = ds[0]
    T_gt = next(g.T_cam_obj for g in frame.gt if g.obj_id == 10)
    info = ds.models_info[10]
    T_est = T_gt @ info.symmetries_discrete[0]
    T_est[:3, 3] += [0.003, -0.002, 0.004]
    full = ds.model_points(10)
    try:
        from scipy.spatial import cKDTree
    except ImportError:
        cKDTree = None
    for n in (1000, 4000):
        X = subsample_evenly(full, n)
        ours, v = best_of(lambda: metrics.add_s(T_est, T_gt, X, max_points=n))
        A = X @ T_est[:3, :3].T + T_est[:3, 3]
        B = X @ T_gt[:3, :3].T + T_gt[:3, 3]
        if cKDTree is not None:
            ref, w = best_of(lambda: float(cKDTree(B).query(A)[0].mean()))
            row(f"add_s, eggbox, {n} points", ours, ref, "SciPy cKDTree", abs(v - w) < 1e-9)
        if n <= 1000:
            ref, w = best_of(lambda: float(np.mean([np.linalg.norm(B - p, axis=1).min() for p in A])), 2)
            row(f"add_s, eggbox, {n} points", ours, ref, "NumPy per-point loop", abs(v - w) < 1e-9)
    X = subsample_evenly(full, 2000)
    syms = info.symmetry_transforms()
    ours, v = best_of(lambda: metrics.mssd(T_est, T_gt, X, syms))

    def loop():
        A = X @ T_est[:3, :3].T + T_est[:3, 3]
        return min(np.linalg.norm(A - (X @ (T_gt @ S)[:3, :3].T + (T_gt @ S)[:3, 3]), axis=1).max() for S in syms)

    ref, w = best_of(loop)
    row("mssd, eggbox, 2000 points, 2 syms", ours, ref, "loop over symmetries", abs(v - w) < 1e-12)
    cyl = pm.datasets.ModelInfo(1, 0.1, symmetries_continuous=[(np.array([0, 0, 1.0]), np.zeros(3))])
    csyms = cyl.symmetry_transforms()
    X = subsample_evenly(full, 500)
    ours, v = best_of(lambda: metrics.mssd(T_est, T_gt, X, csyms), 3)

    def loop2():
        A = X @ T_est[:3, :3].T + T_est[:3, 3]
        return min(np.linalg.norm(A - (X @ (T_gt @ S)[:3, :3].T + (T_gt @ S)[:3, 3]), axis=1).max() for S in csyms)

    ref, w = best_of(loop2, 3)
    row(f"mssd, 500 points, {len(csyms)} syms (continuous)", ours, ref, "loop over symmetries", abs(v - w) < 1e-12)

    bench_vsd(ds, frame, T_est, T_gt, info.diameter)

    t = time.perf_counter()
    oracle = evaluation.OracleEstimator(ds)
    result = evaluation.evaluate(ds, oracle, progress=False)
    elapsed = time.perf_counter() - t
    print(
        f"\nevaluate(LMO sample, oracle): {len(result.instances)} instances, {len(ds)} frames, "
        f"{elapsed:.2f} s in all (incl. reading every frame twice); recall ADD 10 % = "
        f"{result.summary('all').recall_add:.3f}"
    )


def bench_vsd(ds, frame, T_est, T_gt, diameter):
    from posemotion.evaluation import vsd as V
    from posemotion.render import render_many

    mesh = pm.Mesh.load(ds.model_path(10), scale=0.001)
    H, W = frame.color.shape[:2]
    depth = render_many(mesh, T_gt[None], frame.K, (W, H), crop=False, normals=False, color=False)[0].depth_mm
    T_off = T_est.copy()
    T_off[:3, 3] += [0.004, 0.0, 0.01]
    ours, v = best_of(lambda: V.vsd(T_off, T_gt, mesh, frame.K, depth, diameter), 10)

    def full_frame():
        est, gt = render_many(
            mesh, np.stack([T_off, T_gt]), frame.K, (W, H), crop=False, shade=False, normals=False, color=False
        )
        f = V.distance_factors(frame.K, 0, 0, W, H)
        de, dg, dt = est.depth * 1e3 * f, gt.depth * 1e3 * f, depth * f
        vg = (dg > 0) & ((dg - dt <= 15) | (depth == 0))
        ve = (de > 0) & ((de - dt <= 15) | (depth == 0) | vg)
        inter, n = vg & ve, int((vg | ve).sum())
        rel = np.abs(de[inter] - dg[inter]) / (1e3 * diameter)
        return np.array([((rel >= t).sum() + n - inter.sum()) / n for t in V.BOP_VSD_TAUS])

    ref, w = best_of(full_frame, 5)
    row("vsd, eggbox, 10 taus (window)", ours, ref, "full-frame renders", bool(np.allclose(v, w, atol=2e-3)))


if __name__ == "__main__":
    main()
