"""Real frames (issue 5 acceptance): the 20 RGB frames of tests/data/lmo_sample (LM-O,
heavy occlusion, BOP ground truth) and the bundled bearing RGB-D frame.

LM-O: per object detection recall and pose errors through posemotion.evaluation (ADD or
ADD-S at 10 % of the diameter, rotation degrees, translation mm), RGB only.
Bearing: the pipeline's pose against the ArUco ground truth (symmetry-aware rotation error
= angle between the model y axes; mean reprojection distance of model points, minimised
over rotations about the axis; median |depth residual| of the visible surface against the
measured depth, since the ground truth's depth is ~37 mm off the sensor's).

    python tests/benchmarks/bench_pose_lmo.py [templates per object] [radii m, comma-separated] [edge_refine k,...]
"""

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from posemotion import evaluation
from posemotion.app import bearing as pipelines
from posemotion.app.dataset_estimator import dataset_estimator
from posemotion.evaluation import datasets, metrics

DATA = Path(__file__).resolve().parents[1] / "data" / "lmo_sample"


def bearing() -> None:
    frame = datasets.BearingFrame()
    t = time.perf_counter()
    det, mesh = pipelines.train_bearing_detector(progress=False)
    t_train = time.perf_counter() - t
    est = pipelines.bearing_estimator(det, mesh)
    t = time.perf_counter()
    hyps = est.estimate(frame.color, frame.depth, frame.K, refine=True)
    t_est = time.perf_counter() - t
    if not hyps:
        print("bearing: no hypothesis")
        return
    h, Tg, K = hyps[0], frame.T_cam_obj, frame.K
    P = mesh.vertices

    def proj(T):
        X = P @ T[:3, :3].T + T[:3, 3]
        return X[:, :2] / X[:, 2:] * [K[0, 0], K[1, 1]] + K[:2, 2]

    def about_y(a):
        c, s = np.cos(a), np.sin(a)
        R = np.eye(4)
        R[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
        return R

    T = h.T_cam_obj
    axis = np.degrees(np.arccos(np.clip(T[:3, 1] @ Tg[:3, 1], -1, 1)))
    reproj = min(np.linalg.norm(proj(T @ about_y(a)) - proj(Tg), axis=1).mean() for a in np.radians(np.arange(360)))
    _, med = est.depth_agreement("bearing", T, frame.depth, K)
    print(
        "| bearing | axis error deg | full rotation error deg | reprojection px (sym.) | median depth residual mm | "
        "z mm (GT z) | train/load s | estimate s |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    print(
        f"| refined={h.refined} icp={h.icp_accepted} | {axis:.2f} | {metrics.rotation_error_deg(T, Tg):.1f} | "
        f"{reproj:.2f} | {1000 * med:.2f} | {1000 * T[2, 3]:.1f} ({1000 * Tg[2, 3]:.1f}) | "
        f"{t_train:.1f} | {t_est:.1f} |"
    )


def lmo(templates: int, radius: float, edge_refine=(0,)) -> None:
    scene = datasets.open_dataset(DATA)
    with tempfile.TemporaryDirectory() as cache:
        for k in edge_refine:
            t = time.perf_counter()
            est = dataset_estimator(
                scene, templates=templates, radius=radius, cache_dir=cache, progress=False, edge_refine=k
            )
            t_train = time.perf_counter() - t  # the first builds the cache, the others load it
            t = time.perf_counter()
            res = evaluation.evaluate(scene, est, progress=False)
            t_eval = time.perf_counter() - t
            print(
                f"\nLM-O sample, RGB only, {templates} template sets per object at {radius} m, edge_refine={k} "
                f"(training/loading {t_train:.0f} s for {len(scene.objects)} objects, {t_eval:.0f} s for the frames):"
            )
            print(res.table())


if __name__ == "__main__":
    bearing()
    lmo(
        int(sys.argv[1]) if len(sys.argv) > 1 else 1000,
        [float(r) for r in sys.argv[2].split(",")] if len(sys.argv) > 2 else [0.9],
        [int(k) for k in sys.argv[3].split(",")] if len(sys.argv) > 3 else [0, 3],
    )
