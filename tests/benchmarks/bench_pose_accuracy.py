"""Synthetic ground truth for the pose estimator (issue 5 acceptance): orientation and
translation error against the number of template sets, beside the solid-angle prediction.

Each model of tests/data/lmo_sample/models is rendered at random poses that are not
template poses (posemotion.pose_accuracy), composited over the real lmo frames, estimated
from RGB only, no ICP; two stages: the template match alone (orientation = matched view +
roll, eq. 3.6-3.9) and with the dense edge-orientation local search (edge_refine=2).

    python tests/benchmarks/bench_pose_accuracy.py [poses] [sets,...] [models,...] [out.npz]
    (full: 200 poses, 100,300,1000,3000 sets, all 8 models; the optional npz keeps every
    per-pose error, so runs over disjoint model lists can be pooled: --pool a.npz b.npz)
"""

import sys
import time
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion.experiments import orientation as pose_accuracy
from posemotion.io import image as imageio

DATA = Path(__file__).resolve().parents[1] / "data" / "lmo_sample"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])


def pooled(rows: dict, sets: list) -> str:
    out = [
        "| stage | sets | predicted max deg | nearest view median deg | detected | rot median deg | rot p90 deg | "
        "trans median mm |",
        "|" + " --- |" * 8,
    ]
    for stage in ("match", "+edges"):
        for i, n in enumerate(sets):
            rs = [v[i] for k, v in rows.items() if k.endswith(" " + stage)]
            rot = np.concatenate([r.rotation_deg for r in rs])
            tra = np.concatenate([r.translation_mm for r in rs])
            near = np.concatenate([r.nearest_deg for r in rs])
            out.append(
                f"| {stage} | {n} | {rs[0].predicted_deg:.2f} | {np.median(near):.2f} | "
                f"{np.mean(np.isfinite(rot)):.2f} | {np.median(rot):.2f} | {np.quantile(rot, 0.9):.2f} | "
                f"{np.median(tra):.1f} |"
            )
    return "\n".join(out)


def save(path: str, rows: dict) -> None:
    data = {}
    for name, rs in rows.items():
        for r in rs:
            key = f"{name}|{r.n_sets}|{r.trained}|{r.predicted_deg!r}|{r.train_seconds!r}|{r.estimate_seconds!r}"
            data[key] = np.stack([r.rotation_deg, r.translation_mm, r.nearest_deg])
    np.savez(path, **data)


def load(paths: list) -> dict:
    rows = {}
    for p in paths:
        with np.load(p) as f:
            for key in f.files:
                name, n, trained, pred, ts, te = key.split("|")
                a = f[key]
                rows.setdefault(name, []).append(
                    pose_accuracy.AccuracyRow(int(n), int(trained), float(pred), a[0], a[1], float(ts), float(te), a[2])
                )
    return rows


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--pool":
        rows = load(sys.argv[2:])
        sets = sorted({r.n_sets for rs in rows.values() for r in rs})
        print(pose_accuracy.table(rows))
        print()
        print("All models pooled (median over every test pose):")
        print(pooled(rows, sets))
        return
    poses = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    sets = [int(s) for s in sys.argv[2].split(",")] if len(sys.argv) > 2 else [100, 300, 1000, 3000]
    models = sys.argv[3].split(",") if len(sys.argv) > 3 else [p.stem for p in sorted((DATA / "models").glob("*.ply"))]
    bgs = [imageio.read_color(p) for p in sorted((DATA / "rgb").glob("*.png"))]
    rows = {}
    t0 = time.perf_counter()
    for name in models:
        mesh = pm.Mesh.load(DATA / "models" / f"{name}.ply", scale=0.001)
        by_stage = pose_accuracy.synthetic_accuracy_stages(
            mesh, name, K, bgs, n_sets=sets, n_poses=poses, stages={"match": 0, "+edges": 2}
        )
        for stage, rs in by_stage.items():
            rows[f"{name} {stage}"] = rs
        print(pose_accuracy.table({k: v for k, v in rows.items() if k.startswith(name)}), flush=True)
    print(f"\n{poses} poses per model, elevation 10-80 deg, radius 0.6 m, {time.perf_counter() - t0:.0f} s\n")
    print(pose_accuracy.table(rows))
    if len(sys.argv) > 4:
        save(sys.argv[4], rows)
    print()
    print("All models pooled (median over every test pose):")
    print(pooled(rows, sets))


if __name__ == "__main__":
    main()
