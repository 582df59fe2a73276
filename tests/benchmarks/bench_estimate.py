"""Whole ``PoseEstimator.estimate()`` time per 640 x 480 frame against the LINEMOD match alone,
for the two live-rate cases of the pose-estimation targets.

1. **RGB-D, one object, 3000 template sets**: the cat of LM-O (obj_000006) trained with
   colour gradients + depth normals over 3000 views (Fibonacci directions over the upper
   hemisphere and 10 degrees below it, radii 0.75, 0.95 and 1.2 m); frames from
   ``pm.datasets.synthesize_scenes`` (the 8 LM-O objects standing on the bundled real
   backgrounds, so the cat has 7 kinds of distractors), every frame that shows the cat.
   Open-world ``estimate(color, depth, K)`` (refinement of the best ``max_refine`` by ICP)
   and known instances ``targets={"cat": n}`` (verification of several views per object).
2. **RGB only, 8 objects x 2000 sets**: the 20 real frames of tests/data/lmo_sample with the
   templates ``posemotion evaluate`` trains for them (``dataset_estimator``'s recipe, colour
   gradients, at 2000 sets per object: 95 Fibonacci views over elevations -15 to 90 degrees
   x 3 distances x 7 in-plane angles); open-world and known instances (each frame's
   annotated objects).

Columns: the median and 90th percentile over the frames of the whole call, the median of
``Detector.match`` alone on the same frame (the reference inside the same run: absolute
times drift with the machine's load), their ratio, and the target. Matching uses 2 threads.

    python tests/benchmarks/bench_estimate.py [--frames N] [--cache DIR]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion.app.dataset_estimator import dataset_estimator
from posemotion.evaluation.datasets import open_dataset
from posemotion.evaluation.datasets.bop import BopScene
from posemotion.linemod import Detector
from posemotion.pose import PoseEstimator

HERE = Path(__file__).resolve().parent
LMO = HERE.parent / "data" / "lmo_sample"
OBJECTS = [1, 5, 6, 8, 9, 10, 11, 12]
CAT = 6


def timed(f, repeats: int = 1):
    """(result, best wall seconds over ``repeats`` calls)."""
    best, out = float("inf"), None
    for _ in range(repeats):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return out, best


def rgbd_frames(cache: Path, n_frames: int):
    """Generated RGB-D frames that show the cat (cached)."""
    folder = cache / "scenes"
    if not (folder / "done").is_file():
        meshes = {o: pm.Mesh.load(LMO / "models" / f"obj_{o:06d}.ply", scale=0.001) for o in OBJECTS}
        pm.datasets.synthesize_scenes(
            meshes,
            max(4, n_frames // 2),
            output=folder,
            images_per_scene=5,
            objects_per_image=(2, 4),
            distance=(0.65, 1.3),
            min_visib_fract=0.5,
            rest_axes={o: [[0.0, 0.0, 1.0]] for o in OBJECTS},
            seed=11,
            overwrite=True,
        )
        (folder / "done").write_text("ok")
    frames = []
    for s in sorted(p for p in folder.iterdir() if p.is_dir() and p.name != "models"):
        frames += [f for f in BopScene(s) if any(g.obj_id == CAT for g in f.gt)]
    return frames[:n_frames]


def cat_detector(cache: Path, K) -> tuple:
    path = cache / "cat-3000.pmdet"
    mesh = pm.Mesh.load(LMO / "models" / f"obj_{CAT:06d}.ply", scale=0.001)
    if path.is_file():
        det = Detector.load(str(path))
    else:
        det = Detector(modalities=("color_gradient", "depth_normal"), num_threads=2)
        views = pm.sample_views(n=1000, radius=[0.75, 0.95, 1.2], elevation=(-10.0, 90.0))
        pm.train_object(det, mesh, "cat", K=K, size=(640, 480), views=views, progress=False)
        det.save(str(path))
    det.num_threads = 2
    return det, mesh


def row(label, calls, matches, target_ms):
    calls, matches = np.asarray(calls) * 1e3, np.asarray(matches) * 1e3
    med, p90, m = np.median(calls), np.percentile(calls, 90), np.median(matches)
    met = "yes" if med <= target_ms else "no"
    return f"| {label} | {len(calls)} | {med:.0f} | {p90:.0f} | {m:.0f} | {med / m:.1f} | {target_ms:.0f} | {met} |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=20, help="RGB-D frames (default 20)")
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "posemotion-bench-estimate")
    args = ap.parse_args()
    if args.frames < 1:
        ap.error("--frames: expected a positive count")
    args.cache.mkdir(parents=True, exist_ok=True)
    rows = []

    frames = rgbd_frames(args.cache, args.frames)
    det, mesh = cat_detector(args.cache, frames[0].K)
    est = PoseEstimator(det, {"cat": mesh})
    open_world, known, match = [], [], []
    for f in frames:
        n = sum(g.obj_id == CAT for g in f.gt)
        est.estimate(f.color, f.depth, f.K)  # warm-up: template geometry, first renders
        match.append(timed(lambda: det.match(f.color, depth=f.depth, K=f.K, threshold=80.0), 3)[1])
        open_world.append(timed(lambda: est.estimate(f.color, f.depth, f.K), 3)[1])
        known.append(timed(lambda: est.estimate(f.color, f.depth, f.K, targets={"cat": n}), 3)[1])
    sets = det.num_templates()
    rows.append(row(f"RGB-D, 1 object x {sets} sets, open world", open_world, match, 50))
    rows.append(row(f"RGB-D, 1 object x {sets} sets, known instances", known, match, 50))

    lmo = open_dataset(LMO)
    bop = dataset_estimator(lmo, templates=2000, cache_dir=args.cache, progress=False)
    est8 = bop.estimator
    det8 = est8.detector
    open_world, known, match = [], [], []
    for f in lmo:
        targets = {}
        for g in f.gt:
            targets[f"obj_{g.obj_id:06d}"] = targets.get(f"obj_{g.obj_id:06d}", 0) + 1
        est8.estimate(f.color, None, f.K)
        match.append(timed(lambda: det8.match(f.color, threshold=80.0), 2)[1])
        open_world.append(timed(lambda: est8.estimate(f.color, None, f.K), 2)[1])
        known.append(timed(lambda: est8.estimate(f.color, None, f.K, targets=targets), 2)[1])
    sets8 = det8.num_templates()
    rows.append(row(f"RGB, 8 objects x {sets8 // 8} sets, open world", open_world, match, 150))
    rows.append(row(f"RGB, 8 objects x {sets8 // 8} sets, known instances", known, match, 150))

    print("## estimate() per 640 x 480 frame (2 matcher threads)\n")
    print(f"- machine: {os.cpu_count()} cores, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"- RGB-D frames: {len(frames)} generated frames with the cat; RGB frames: {len(lmo)} of lmo_sample\n")
    print("| case | frames | estimate median ms | p90 ms | match alone ms | ratio | target ms | met |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
