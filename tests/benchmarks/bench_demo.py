"""Benchmark of the demo's own steps (perception is the estimator's: see bench_linemod/bench_icp).

Compares, in the same run, on the demo's real task (the bearing pick-and-place, ~19 s of
set-points at 1 kHz):
* ``setpoints.sample`` (one C++ pass over the sequence) against evaluating the sequence
  one time stamp at a time from Python (``seq.pose(t)``, ``seq.twist(t)`` per sample),
  checking both give the same set-points;
* ``setpoints.write_csv`` (``np.savetxt``) against the ``csv`` module, same text;
* ``pose_errors`` (two renders, the spin search) and the two figures, absolute times;
and prints the whole demo with a given pose (and with perception when it is installed).

Run: ``.venv/bin/python tests/benchmarks/bench_demo.py``
"""

from __future__ import annotations

import csv
import importlib.util
import io
import os
import tempfile
import time
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion.app import demo, plots
from posemotion.motion import setpoints


def best_of(fn, repeat=3):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def row(name, ours, ref, ref_name, agree):
    ratio = ref / ours if ours > 0 and ref == ref else float("nan")
    ref_txt = f"{1e3 * ref:>10.1f}" if ref == ref else f"{'-':>10}"
    ratio_txt = f"{ratio:>7.1f}x" if ratio == ratio else f"{'-':>8}"
    print(f"{name:<34} {1e3 * ours:>10.1f} {ref_txt}  {ratio_txt}  {ref_name:<26} {agree}")


def main() -> None:
    print(f"posemotion {pm.__version__}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
    f = pm.datasets.BearingFrame()
    mesh = pm.Mesh.load(f.model_path, scale=0.001)
    task = demo.plan_demo_task(f.T_cam_obj, mesh, demo.demo_camera_mounting(f))
    seq = task.build()
    print(f"task: {len(seq.motions)} motions, {seq.duration:.2f} s; times in ms (best of 3)\n")
    print(f"{'step':<34} {'posemotion':>10} {'reference':>10}  {'speed-up':>8}  {'reference is':<26} agrees")

    t_ours, pts = best_of(lambda: setpoints.sample(seq, 1000.0))
    ts = pts.t

    def per_sample():
        return np.array([seq.pose(float(t)) for t in ts]), np.array([seq.twist(float(t)) for t in ts])

    t_ref, (H_ref, tw_ref) = best_of(per_sample, repeat=1)
    agree = np.allclose(H_ref, pts.H, atol=1e-12) and np.allclose(tw_ref, pts.twist, atol=1e-12)
    row(f"sample {len(ts)} set-points", t_ours, t_ref, "per-sample Python loop", agree)

    tmp = Path(tempfile.mkdtemp())
    t_ours, _ = best_of(lambda: setpoints.write_csv(tmp / "a.csv", pts))

    def with_csv_module():
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(setpoints.CSV_COLUMNS)
        table = np.column_stack([pts.t, pts.H.reshape(len(pts.t), 16), pts.twist])
        w.writerows([[format(v, ".9g") for v in r] for r in table])
        (tmp / "b.csv").write_text(buf.getvalue())

    t_ref, _ = best_of(with_csv_module)
    same = (tmp / "a.csv").read_text() == (tmp / "b.csv").read_text()
    row("write setpoints.csv", t_ours, t_ref, "csv module", same)

    T = f.T_cam_obj @ pm.se3_exp(np.array([0.0, 0.4, 0.0, 0.0, 0.0, 0.0]))
    t_err, _ = best_of(lambda: demo.pose_errors(T, f.T_cam_obj, mesh, f.K, f.depth))
    row("pose_errors (2 renders, spin search)", t_err, float("nan"), "", "")
    t_det, _ = best_of(lambda: plots.plot_detection(tmp / "d.png", f.color, f.K, mesh.vertices, T, f.T_cam_obj))
    row("detection.png", t_det, float("nan"), "", "")
    steps = [(s.name, *task.step_times(seq)[s.name], s.limits) for s in task.steps]
    t_prof, _ = best_of(lambda: plots.plot_setpoint_profiles(tmp / "p.png", pts, steps))
    row("setpoint_profiles.png", t_prof, float("nan"), "", "")
    t_demo, _ = best_of(lambda: demo.run_demo(tmp / "demo", T_cam_obj=T, quiet=True), repeat=1)
    row("run_demo with a given pose", t_demo, float("nan"), "", "")
    if importlib.util.find_spec("posemotion.pipelines") is not None:
        demo.run_demo(tmp / "warm", quiet=True)  # trains and caches the templates once
        t_full, r = best_of(lambda: demo.run_demo(tmp / "full", quiet=True), repeat=1)
        row("run_demo (cached templates)", t_full, float("nan"), "", f"passes: {r.errors.passes()}")


if __name__ == "__main__":
    main()
