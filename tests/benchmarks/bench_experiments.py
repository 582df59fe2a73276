"""Benchmark of the experiments area: the turntable similarity curve (report 3.5).

Times, in one run:
* the report's full experiment, ``pm.experiments.similarity_curve`` with 41 angles x 100 noisy
  frames x 2 registered template sets (the window search is one ``Detector.match`` per frame,
  threshold 0, no NMS, best match per set), on one thread and on all cores;
* the reference: an exhaustive search of ``Detector.similarity`` over every position within
  +-R pixels of the match's best position, on a few of the same frames (one preprocessing per
  call), measuring how much higher the per-pixel maximum reads than the detector's own
  grid-sampled best (it cannot be lower: the match's best position is among those searched).

Run: ``.venv/bin/python tests/benchmarks/bench_experiments.py [R]`` (default R = 4).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion import experiments as ex

ROOT = Path(__file__).resolve().parents[2]
MESH = ROOT / "tests/data/lmo_sample/models/obj_000008.ply"  # driller


def main(radius: int = 4) -> None:
    mesh = pm.Mesh.load(MESH, scale=0.001)
    print("| run | frames | seconds | ms / frame |")
    print("| --- | ---: | ---: | ---: |")
    times = {}
    for threads in (1, 0):
        t = time.perf_counter()
        ex.similarity_curve(
            None, mesh, registered_deg=(0.0, -10.0), observed_deg=range(-20, 21), observations=100, threads=threads
        )
        times[threads] = time.perf_counter() - t
        print(
            f"| similarity_curve, 41 x 100 x 2 sets, threads={threads} | 4100 | {times[threads]:.1f} | "
            f"{1000 * times[threads] / 4100:.2f} |"
        )

    # Reference on a few frames: exhaustive det.similarity over a (2R+1)^2 window.
    K = ex.LINEMOD_KINECT_K
    size = (640, 480)
    reg = [ex.turntable_pose(mesh, a) for a in (0.0, -10.0)]
    obs = [ex.turntable_pose(mesh, a) for a in (-15.0, -5.0, 0.0, 7.0, 20.0)]
    scenes_reg = ex._scenes(mesh, reg, K, size, None)
    scenes_obs = ex._scenes(mesh, obs, K, size, None)
    det = pm.linemod.Detector(modalities=ex.DEFAULT_MODALITIES)
    tids = [
        det.add_template("object", s.color, s.mask, depth=np.rint(s.depth * 1000).astype(np.uint16), K=K)
        for s in scenes_reg
    ]
    x0, y0, x1, y1 = ex._window(scenes_reg + scenes_obs, size)
    Kw = K.copy()
    Kw[0, 2] -= x0
    Kw[1, 2] -= y0
    rng = np.random.default_rng(0)
    noise = ex.NoiseModel()
    t_match = t_ref = 0.0
    worse = 0
    diffs = []
    for s in scenes_obs:
        c = noise.color(np.ascontiguousarray(s.color[y0:y1, x0:x1]), 1, rng)[0]
        d = noise.depth(np.ascontiguousarray(s.depth[y0:y1, x0:x1]), 1, rng)[0]
        t = time.perf_counter()
        ms = det.match(c, depth=d, K=Kw, threshold=0.0, nms=False)
        t_match += time.perf_counter() - t
        for tid in tids:
            best = max((m for m in ms if m.template_id == tid), key=lambda m: m.similarity)
            t = time.perf_counter()
            ref = best.similarity
            for dy in range(-radius, radius + 1):
                for dx in range(-radius, radius + 1):
                    x, y = best.x + dx, best.y + dy
                    if x < 0 or y < 0 or x + best.width > c.shape[1] or y + best.height > c.shape[0]:
                        continue
                    ref = max(ref, det.similarity(tid, c, depth=d, K=Kw, x=x, y=y).similarity)
            t_ref += time.perf_counter() - t
            diffs.append(ref - best.similarity)
            worse += ref > best.similarity + 1e-4
    n = len(scenes_obs)
    print()
    print(f"| window search ({n} frames, 2 sets) | ms / frame | ratio |")
    print("| --- | ---: | ---: |")
    print(f"| Detector.match, threshold 0, no NMS | {1000 * t_match / n:.2f} | 1.0x |")
    print(f"| exhaustive Detector.similarity, +-{radius} px | {1000 * t_ref / n:.1f} | {t_ref / t_match:.0f}x |")
    print(
        f"\nper-pixel search read higher than the grid-sampled best in {worse} of {len(diffs)} cases "
        f"(mean gain {np.mean(diffs):.2f}, largest {max(diffs):.2f} similarity points)"
    )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 4)
