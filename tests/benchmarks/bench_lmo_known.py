"""LM-O sample in known-instances mode (BOP's task since 2019), RGB only: posemotion's estimator
beside OpenCV's LINE-2D (``cv2.linemod``) with templates from the same renders.

The 20 real frames of tests/data/lmo_sample, 8 objects, heavy occlusion. Each frame's annotated
objects and counts are the targets. Rows:

- posemotion, the default ``PoseEstimator`` in known-instances mode (``estimate(...,
  targets=...)``), with ``edge_refine`` 0 and 8;
- OpenCV LINE-2D: a parity-mode posemotion detector trained on the same views is written with
  ``Detector.save_opencv`` and matched by ``cv2.linemod`` in its own process; per target class
  its best ``n`` matches (LINE-2D has no NMS: a match is skipped when its box overlaps a kept
  one of the class by more than half) become poses the way a LINE-2D user makes them, the
  matched template's training pose moved to the match's position at the template's distance
  (``_core.pose_from_match``, no roll, no refinement).

Scored by ``posemotion.evaluation``: detection (origin in the box), ADD(-S) at 10 % of the
diameter, 2D projection recall at 5 and 10 px, BOP's AR over MSSD and MSPD (no depth: no VSD).
ms/frame is the whole ``estimate()`` for posemotion and ``cv2.linemod``'s ``match`` alone for
OpenCV (its poses cost nothing more).

    python tests/benchmarks/bench_lmo_known.py [templates per object] [radii m] [in-plane deg] [elevation lo,hi deg]
    (comma-separated; the template budget is split over the radii and in-plane angles; the
    defaults are ``dataset_estimator``'s: 4200 sets, 0.7,0.9,1.15 m, -45..45 deg in steps of
    15, elevation -15,90)
"""

import os
import sys
import tempfile
import time
from pathlib import Path

from posemotion import _core
from posemotion.app.dataset_estimator import DEFAULT_ELEVATION, DEFAULT_INPLANE, DEFAULT_RADII, dataset_estimator
from posemotion.evaluation import evaluate, evaluate_results
from posemotion.evaluation.bop_results import BopEstimate, scene_id_of
from posemotion.evaluation.datasets import open_dataset
from posemotion.io import Mesh
from posemotion.linemod import Detector
from posemotion.pose import PoseEstimator
from posemotion.render import sample_views
from posemotion.training import train_object

HERE = Path(__file__).resolve().parent
DATA = HERE.parent / "data" / "lmo_sample"
THRESHOLD = 80.0


def table_row(label, result):
    s = result.summaries()[-1]
    return (
        f"| {label} | {s.detection_recall:.3f} | {s.recall_add:.3f} | {s.recall_proj_2d:.3f} | "
        f"{s.recall_proj_2d_loose:.3f} | {s.ar:.3f} | {s.mean_time_per_frame_ms:.0f} |"
    )


def overlap(a, b):
    """Intersection over the smaller box of two (x, y, w, h) boxes."""
    w = min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0])
    h = min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1])
    return max(w, 0) * max(h, 0) / max(min(a[2] * a[3], b[2] * b[3]), 1)


def line2d(ds, templates, radii, inplane, elevation, cache):
    """OpenCV LINE-2D estimates of every frame (BopEstimate list) and cv2's version."""
    frames = list(ds)
    K = frames[0].K
    H, W = frames[0].color.shape[:2]
    ids = list(ds.objects)
    meshes = {f"obj_{o:06d}": Mesh.load(ds.model_path(o), scale=0.001) for o in ids}
    n = max(1, templates // (len(radii) * len(inplane)))
    views = sample_views(n=n, radius=radii, elevation=elevation, inplane=inplane)
    det = Detector(modalities=("color_gradient",), opencv_parity=True, num_threads=2)
    for name, mesh in meshes.items():
        train_object(det, mesh, name, K, (W, H), views, progress=False)
    from cv2_line2d_client import match_line2d, opencv_template_ids  # beside this script

    global_id = opencv_template_ids(det)
    est = PoseEstimator(det, meshes)  # for the template geometry (training pose, pivot)
    folder = Path(cache) / "line2d"
    det.save_opencv(str(folder))
    targets = [(ds._image_file(ds.rgb_dir, f.image_id), {f"obj_{g.obj_id:06d}" for g in f.gt}) for f in frames]
    answer = match_line2d(folder, THRESHOLD, targets, Path(cache))
    scene = scene_id_of(ds)
    out = []
    for f, res in zip(frames, answer["frames"]):
        wanted = {}
        for g in f.gt:
            wanted[g.obj_id] = wanted.get(g.obj_id, 0) + 1
        by_class = {}
        for cls, tid, x, y, sim in sorted(res["matches"], key=lambda m: -m[4]):
            by_class.setdefault(cls, []).append((tid, x, y, sim))
        for obj, n in wanted.items():
            kept = []
            for tid, x, y, sim in by_class.get(f"obj_{obj:06d}", []):
                gid = global_id[(f"obj_{obj:06d}", tid)]
                info = det.template_info(gid)
                box = (x, y, info["width"], info["height"])
                if any(overlap(box, b) > 0.5 for b, _ in kept):
                    continue
                g = est.geometry(gid)
                T = _core.pose_from_match(g.view, float(x), float(y), K, 0.0, g.pivot, float("nan"))
                kept.append((box, T))
                out.append(BopEstimate(scene, f.image_id, obj, sim / 100.0, T, res["seconds"]))
                if len(kept) == n:
                    break
    return out, answer["version"]


def main() -> None:
    templates = int(sys.argv[1]) if len(sys.argv) > 1 else 4200
    radii = [float(r) for r in sys.argv[2].split(",")] if len(sys.argv) > 2 else list(DEFAULT_RADII)
    inplane = [float(a) for a in sys.argv[3].split(",")] if len(sys.argv) > 3 else list(DEFAULT_INPLANE)
    elevation = tuple(float(e) for e in sys.argv[4].split(",")) if len(sys.argv) > 4 else DEFAULT_ELEVATION
    ds = open_dataset(str(DATA))
    with tempfile.TemporaryDirectory() as cache:
        cache = os.environ.get("POSEMOTION_CACHE", cache)
        rows = []
        for k in (0, 8):
            est = dataset_estimator(
                ds,
                templates=templates,
                radius=radii,
                inplane=inplane,
                elevation=elevation,
                cache_dir=cache,
                progress=False,
                edge_refine=k,
            )
            t = time.perf_counter()
            result = evaluate(ds, est, progress=False, known_instances=True)
            rows.append(table_row(f"posemotion, known instances, edge_refine={k}", result))
            print(f"posemotion edge_refine={k}: {time.perf_counter() - t:.1f} s", file=sys.stderr)
        with tempfile.TemporaryDirectory() as work:
            estimates, version = line2d(ds, templates, radii, inplane, elevation, work)
        rows.append(table_row(f"OpenCV {version} LINE-2D (cv2.linemod), same renders", evaluate_results(ds, estimates)))
    print(
        f"LM-O sample, 20 frames, RGB only, 8 objects, {templates} template sets per object at "
        f"{', '.join(f'{r:g}' for r in radii)} m, in-plane {', '.join(f'{a:g}' for a in inplane)} deg, "
        f"elevation {elevation[0]:g} to {elevation[1]:g} deg, "
        f"threshold {THRESHOLD:g} %, known instances"
    )
    print("| method | detected | ADD(-S) 10 % | Proj 5 px | Proj 10 px | AR (MSSD, MSPD) | ms/frame |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for r in rows:
        print(r)


if __name__ == "__main__":
    main()
