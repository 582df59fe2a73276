"""Training throughput of posemotion.train_object and render speed (issue 5).

Prints a table per model and modality set: template sets per second of train_object (C++
train_views: every thread renders a view and trains its set, GIL released) on 2 threads and on
1, wall-clock and per CPU-second of this process (on a loaded shared machine the CPU figure x 2
is what 2 idle cores give); in the same run the previous Python pipeline (render_many batches in
a worker thread overlapped with add_template on the main thread) and the naive loop (render one
view, add it, next), and the render rate alone. Reference figure (not measured here; OpenCV is
not a dependency of the Python package): OpenCV's cv::linemod addTemplate costs 28-57 ms per
template set (issue 5), i.e. 18-36 sets/s.

    python tests/benchmarks/bench_training.py [views]
"""

import concurrent.futures as futures
import os
import sys
import time
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion import linemod

DATA = Path(__file__).resolve().parents[1] / "data" / "lmo_sample" / "models"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])
SIZE = (640, 480)
PAD = 6


def timed(fn, n):
    """(sets per wall second, sets per CPU-second of this process)."""
    t, c = time.perf_counter(), time.process_time()
    fn()
    return n / (time.perf_counter() - t), n / (time.process_time() - c)


def padded(r):
    x0, y0, w, h = r.bbox
    px0, py0 = max(0, x0 - PAD), max(0, y0 - PAD)
    px1, py1 = min(SIZE[0], x0 + w + PAD), min(SIZE[1], y0 + h + PAD)
    sl = (slice(y0 - py0, y0 - py0 + h), slice(x0 - px0, x0 - px0 + w))
    color = np.zeros((py1 - py0, px1 - px0, 3), np.uint8)
    mask = np.zeros(color.shape[:2], np.uint8)
    depth = np.zeros(color.shape[:2], np.uint16)
    color[sl], mask[sl], depth[sl] = r.color, r.mask, r.depth_mm
    Kc = K.copy()
    Kc[0, 2] -= px0
    Kc[1, 2] -= py0
    return color, mask, depth, Kc


def add(det, r, T):
    if r.bbox[2] == 0:
        return
    color, mask, depth, Kc = padded(r)
    try:
        det.add_template("x", color, mask, depth=depth, K=Kc, T_cam_obj=T)
    except ValueError:
        pass


def python_pipeline(mesh, views, mods, batch=64):
    """The previous train_object: render_many batches (2 threads) in a worker thread while the
    main thread runs add_template on the previous batch."""
    det = linemod.Detector(modalities=mods)
    render = lambda lo: pm.render_many(
        mesh, views[lo : lo + batch], K, SIZE, crop=True, normals=False, cull_back="auto"
    )
    with futures.ThreadPoolExecutor(max_workers=1) as pool:
        pending = pool.submit(render, 0)
        for lo in range(0, len(views), batch):
            renders = pending.result()
            if lo + batch < len(views):
                pending = pool.submit(render, lo + batch)
            for r, T in zip(renders, views[lo : lo + batch]):
                add(det, r, T)


def naive(mesh, views, mods):
    det = linemod.Detector(modalities=mods)
    for T in views:
        add(det, pm.render(mesh, T, K, SIZE, crop=True, normals=False, cull_back="auto"), T)


def main(n: int) -> None:
    views = pm.sample_views(n=n, radius=0.6, elevation=(0.0, 90.0))
    print(f"cores: {os.cpu_count()}, load average: {os.getloadavg()[0]:.1f} (shared machine), views: {n}")
    print("sets/s: wall-clock; /CPU-s: per CPU-second of this process (x 2 = what 2 idle cores give)")
    print(
        "| model | faces | modalities | render views/CPU-s | train_object 2 thr sets/s | /CPU-s | 1 thr sets/s "
        "| previous pipeline sets/s | /CPU-s | naive sets/s | 2 thr / previous (CPU) | vs OpenCV 18-36/s |"
    )
    print("| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
    for obj in ("obj_000001", "obj_000008", "obj_000005"):
        mesh = pm.Mesh.load(DATA / f"{obj}.ply", scale=0.001)
        _, render_cpu = timed(
            lambda: pm.render_many(mesh, views, K, SIZE, crop=True, threads=1, normals=False, cull_back="auto"), n
        )
        for mods in (("color_gradient",), ("color_gradient", "depth_normal")):
            res = {}
            for threads in (2, 1):
                det = linemod.Detector(modalities=mods)
                res[threads] = timed(
                    lambda: pm.train_object(det, mesh, "x", K, SIZE, views, threads=threads, progress=False), n
                )
            prev = timed(lambda: python_pipeline(mesh, views, mods), n)
            m = max(20, n // 5)
            slow, _ = timed(lambda: naive(mesh, views[:m], mods), m)
            wall2, cpu2 = res[2]
            print(
                f"| {obj} | {len(mesh.faces)} | {'+'.join(x.split('_')[1] for x in mods)} | {render_cpu:.0f} | "
                f"{wall2:.0f} | {cpu2:.0f} | {res[1][0]:.0f} | {prev[0]:.0f} | {prev[1]:.0f} | {slow:.0f} | "
                f"{cpu2 / prev[1]:.2f}x | {wall2 / 36:.0f}-{wall2 / 18:.0f}x |"
            )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 500)
