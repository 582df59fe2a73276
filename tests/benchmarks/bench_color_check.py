"""The estimator's colour check: surface samples per template set against a render per
hypothesis. Prints a table; not collected by pytest.

    python tests/benchmarks/bench_color_check.py [--frames 20] [--matches 200]

On the frames of tests/data/lmo_sample, each of the 8 objects' best LINEMOD matches (the
templates ``posemotion evaluate`` trains: ``dataset_estimator``'s recipe at 2000 sets per
object) are turned into hypotheses as the estimator's first pass does (corner of the match,
roll, template distance). Their colour agreement is computed

- by the reference: a render of the full mesh at each hypothesis at the scene's resolution
  (``_core.color_agreements``);
- by a render per hypothesis of the clustered colour mesh at a quarter resolution, the
  estimator's previous check;
- by ``_core.ColorSampleBank`` at the estimator's settings, on first use (the samples of each
  template set are taken) and once held.

Columns: microseconds per hypothesis (wall time, 2 threads; the ratio to the reference in the
same run) and the mean and 95th percentile of |agreement - reference| over all hypotheses.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from posemotion import _core
from posemotion.app.dataset_estimator import dataset_estimator
from posemotion.evaluation.datasets import open_dataset
from posemotion.pose import checks as C
from posemotion.pose.scene import Scene

LMO = Path(__file__).resolve().parents[1] / "data" / "lmo_sample"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=20, help="LM-O frames (default 20)")
    ap.add_argument("--matches", type=int, default=200, help="matches per object and frame (default 200)")
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "posemotion-bench-estimate")
    args = ap.parse_args()
    if args.frames < 1 or args.matches < 1:
        ap.error("--frames, --matches: expected positive counts")
    args.cache.mkdir(parents=True, exist_ok=True)
    lmo = open_dataset(LMO)
    est = dataset_estimator(lmo, templates=2000, cache_dir=args.cache, progress=False).estimator
    checks = est.checks
    times = {"reference": 0.0, "quarter": 0.0, "first": 0.0, "held": 0.0}
    values: dict = {k: [] for k in times}
    count = 0
    for f in list(lmo)[: args.frames]:
        scene = Scene(f.color, None, f.K)
        matches = est.detector.match(f.color, threshold=est.settings.threshold)
        for cid in checks.color_meshes:
            ms = [m for m in matches if m.class_id == cid][: args.matches]
            hyps = [h for h in est._hypotheses(ms, scene, check=False, align=False) if h is not None]
            if not hyps:
                continue
            T = np.array([h.T_cam_obj for h in hyps])
            used = [(h.template_id, est.templates[h.template_id]) for h in hyps]
            full, coarse = checks.meshes[cid].renderer, checks.color_meshes[cid].renderer
            runs = {
                "reference": lambda: _core.color_agreements(
                    full, T, f.K, f.color, C.COLOR_SAMPLES, C.SATURATION_GREY, C.HUE_TOLERANCE_DEG, 1.0
                ),
                "quarter": lambda: _core.color_agreements(
                    coarse, T, f.K, f.color, C.COLOR_SAMPLES, C.SATURATION_GREY, C.HUE_TOLERANCE_DEG, 0.25
                ),
                "first": lambda: (checks._color_banks.pop(cid, None), checks.color_fractions(cid, used, T, scene))[1],
                "held": lambda: checks.color_fractions(cid, used, T, scene),
            }
            for name, run in runs.items():
                t = time.perf_counter()
                values[name].append(np.asarray(run()))
                times[name] += time.perf_counter() - t
            count += len(hyps)
    ref = np.concatenate(values["reference"])
    print("## Colour check per hypothesis (LM-O first-pass hypotheses)\n")
    print(f"- machine: {os.cpu_count()} cores, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"- {count} hypotheses of 8 objects over {min(args.frames, len(lmo))} frames\n")
    print("| method | us per hypothesis | ratio to reference | mean abs diff | p95 abs diff |")
    print("| --- | ---: | ---: | ---: | ---: |")
    labels = {
        "reference": "render of the full mesh, full resolution (reference)",
        "quarter": "render of the colour mesh, quarter resolution",
        "first": "ColorSampleBank, first use (samples taken)",
        "held": "ColorSampleBank, samples held",
    }
    for name, label in labels.items():
        us = 1e6 * times[name] / count
        d = np.abs(np.concatenate(values[name]) - ref)
        ratio = times[name] / times["reference"]
        print(f"| {label} | {us:.1f} | {ratio:.2f} | {d.mean():.4f} | {np.percentile(d, 95):.3f} |")


if __name__ == "__main__":
    main()
