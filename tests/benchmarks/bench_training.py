"""Training throughput of posemotion.train_object and render speed (issue 5).

Prints a table per model and modality set: template sets per second of train_object
(batched C++ renders on all cores, GIL released, overlapped with training), the naive loop
(render one view, add it, next) in the same run, and the render rate alone. Reference
figure (not measured here; OpenCV is not a dependency of the Python package): OpenCV's
cv::linemod addTemplate costs 28-57 ms per template set (issue 5), i.e. 18-36 sets/s.

    python tests/benchmarks/bench_training.py [views]
"""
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


def naive(mesh, views, mods):
    det = linemod.Detector(modalities=mods)
    t = time.perf_counter()
    for T in views:
        r = pm.render(mesh, T, K, SIZE, normals=False)
        try:
            det.add_template("x", r.color, r.mask, depth=r.depth_mm, K=K, T_cam_obj=T)
        except ValueError:
            pass
    return len(views) / (time.perf_counter() - t)


def main(n: int) -> None:
    views = pm.sample_views(n=n, radius=0.6, elevation=(0.0, 90.0))
    print(f"cores: {os.cpu_count()}, load average: {os.getloadavg()[0]:.1f}, views: {n}")
    print("| model | faces | modalities | render views/s | train_object sets/s | naive loop sets/s | ratio | vs OpenCV 18-36/s |")
    print("| --- | ---: | --- | ---: | ---: | ---: | ---: | --- |")
    for obj in ("obj_000001", "obj_000005", "obj_000008"):
        mesh = pm.Mesh.load(DATA / f"{obj}.ply", scale=0.001)
        t = time.perf_counter()
        pm.render_many(mesh, views, K, SIZE, crop=True, normals=False, cull_back="auto")
        render_rate = n / (time.perf_counter() - t)
        for mods in (("color_gradient",), ("color_gradient", "depth_normal")):
            det = linemod.Detector(modalities=mods)
            res = pm.train_object(det, mesh, "x", K, SIZE, views, progress=False)
            slow = naive(mesh, views[: max(20, n // 5)], mods)
            print(f"| {obj} | {len(mesh.faces)} | {'+'.join(m.split('_')[1] for m in mods)} | {render_rate:.0f} | "
                  f"{res.rate:.0f} | {slow:.0f} | {res.rate / slow:.1f}x | {res.rate / 36:.0f}-{res.rate / 18:.0f}x |")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 500)
