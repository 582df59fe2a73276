"""Synthetic ground truth for the pose estimator (issue 5 acceptance): orientation and
translation error against the number of template sets, beside the solid-angle prediction.

Each model of tests/data/lmo_sample/models is rendered at random poses that are not
template poses (posemotion.pose_accuracy), composited over the real lmo frames, estimated
from RGB only, no ICP; two stages: the template match alone (orientation = matched view +
roll, eq. 3.6-3.9) and with the dense edge-orientation local search (edge_refine=2).

    python tests/benchmarks/bench_pose_accuracy.py [poses] [sets,...] [models,...]
    (full: 200 poses, 100,300,1000,3000 sets, all 8 models)
"""
import sys
import time
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion import imageio, pose_accuracy

DATA = Path(__file__).resolve().parents[1] / "data" / "lmo_sample"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])


def main() -> None:
    poses = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    sets = [int(s) for s in sys.argv[2].split(",")] if len(sys.argv) > 2 else [100, 300, 1000, 3000]
    models = sys.argv[3].split(",") if len(sys.argv) > 3 else [p.stem for p in sorted((DATA / "models").glob("*.ply"))]
    bgs = [imageio.read_color(p) for p in sorted((DATA / "rgb").glob("*.png"))]
    rows = {}
    t0 = time.perf_counter()
    for name in models:
        mesh = pm.Mesh.load(DATA / "models" / f"{name}.ply", scale=0.001)
        rows[f"{name} match"] = pose_accuracy.synthetic_accuracy(mesh, name, K, bgs, n_sets=sets, n_poses=poses)
        rows[f"{name} +edges"] = pose_accuracy.synthetic_accuracy(mesh, name, K, bgs, n_sets=sets, n_poses=poses,
                                                                  edge_refine=2)
        print(pose_accuracy.table({k: v for k, v in rows.items() if k.startswith(name)}), flush=True)
    print(f"\n{poses} poses per model, elevation 10-80 deg, radius 0.6 m, {time.perf_counter() - t0:.0f} s\n")
    print(pose_accuracy.table(rows))


if __name__ == "__main__":
    main()
