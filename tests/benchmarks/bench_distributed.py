"""Benchmark of evaluation on Dask: in-process against a local cluster of 2 worker processes.

On a generated BOP scene (``synthesize_scenes`` of LM-O models over the bundled RGB-D
backgrounds, with depth: VSD and ICP run) or on the LINEMOD-Occluded sample (``--lmo``, RGB
only), with the command line's estimator (``dataset_estimator``: LINEMOD templates trained
once into a temporary cache, the pose stages, depth refinement when there is depth). Prints:

* wall time of ``evaluate`` in-process and with ``scheduler=`` a 2-worker ``LocalCluster``
  (processes, one thread each; the cluster's start is timed apart), the speed-up, and
  whether the results are identical (everything but the measured times);
* the engine's own cost per frame: the same two runs with an estimator that returns nothing
  and VSD off, so what is left is reading, shipping and scoring empty frames; the
  difference per frame is the overhead a frame pays for running as a Dask task;
* the size of the estimator as shipped (pickled, with its detector) and the time to pickle it.

Run: ``.venv/bin/python tests/benchmarks/bench_distributed.py [--lmo] [--images 24]
[--templates 300]`` (needs ``pip install ".[distributed]"``). The machine's load average is
printed: other jobs on a 2-core machine take from both runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import pickle
import tempfile
import time
from pathlib import Path

import posemotion as pm
from posemotion.app.dataset_estimator import dataset_estimator
from posemotion.evaluation import evaluate

ROOT = Path(__file__).resolve().parents[2]
LMO = ROOT / "tests/data/lmo_sample"
OBJECTS = [1, 5, 8, 9]


def comparable(result):
    rows = [repr(dataclasses.astuple(dataclasses.replace(r, time_s=0.0))) for r in result.instances]
    est = [(e.im_id, e.obj_id, float(e.score), e.T_cam_obj.tobytes()) for e in result.estimates]
    return rows, est


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def generated_scene(folder: Path, images: int) -> pm.datasets.BopScene:
    meshes = {o: pm.Mesh.load(LMO / f"models/obj_{o:06d}.ply", scale=0.001) for o in OBJECTS}
    scenes = pm.datasets.synthesize_scenes(
        meshes, 1, output=folder / "scenes", images_per_scene=images, objects_per_image=(2, 4), seed=1, progress=False
    )
    models = folder / "scenes" / "models"
    models.mkdir(exist_ok=True)
    for o in OBJECTS:  # the scene reads its models (VSD, points) from a models/ folder beside it
        (models / f"obj_{o:06d}.ply").symlink_to(LMO / f"models/obj_{o:06d}.ply")
    info = (LMO / "models/models_info.json").read_text()
    (models / "models_info.json").write_text(info)
    return pm.datasets.BopScene(scenes[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lmo", action="store_true", help="the LINEMOD-Occluded sample (20 frames, no depth)")
    ap.add_argument("--images", type=int, default=24, help="frames of the generated scene (default: 24)")
    ap.add_argument("--templates", type=int, default=300, help="template sets per object (default: 300)")
    args = ap.parse_args()
    import distributed

    tmp = Path(tempfile.mkdtemp(prefix="bench-distributed-"))
    if args.lmo:
        ds = pm.datasets.BopScene(LMO)
        objects = OBJECTS
        what = f"LM-O sample, {len(ds)} frames (RGB), objects {objects}"
    else:
        t_gen, ds = timed(lambda: generated_scene(tmp, args.images))
        objects = sorted({g.obj_id for i in ds.image_ids for g in ds.ground_truth(i)})
        what = f"generated scene, {len(ds)} RGB-D frames of LM-O objects {objects} (written in {t_gen:.1f} s)"
    t_train, est = timed(
        lambda: dataset_estimator(ds, templates=args.templates, objects=objects, cache_dir=tmp, progress=False)
    )
    t_pickle, blob = timed(lambda: pickle.dumps(est))
    n = len(ds)
    print(f"data: {what}")
    print(
        f"estimator: {args.templates} template sets per object, trained in {t_train:.1f} s; pickled "
        f"{len(blob) / 1e6:.1f} MB in {1e3 * t_pickle:.0f} ms (shipped once per worker)"
    )
    print(f"machine: {os.cpu_count()} cores, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")

    def nothing(color, depth, K):
        return []

    t_serial, serial = timed(lambda: evaluate(ds, est, objects=objects, progress=False))
    t_noop_serial, _ = timed(lambda: evaluate(ds, nothing, objects=objects, progress=False, compute_vsd=False))
    t_start = time.perf_counter()
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = distributed.Client(cluster)
    client.wait_for_workers(2)
    t_start = time.perf_counter() - t_start
    try:
        t_dask, on_dask = timed(lambda: evaluate(ds, est, objects=objects, progress=False, scheduler=client))
        t_noop_dask, _ = timed(
            lambda: evaluate(ds, nothing, objects=objects, progress=False, compute_vsd=False, scheduler=client)
        )
    finally:
        client.close()
        cluster.close()
    same = comparable(on_dask) == comparable(serial)
    print(f"local cluster of 2 worker processes started in {t_start:.1f} s (not in the times below)\n")
    print(f"{'run':<34} {'wall s':>8} {'ms/frame':>9} {'speed-up':>9}  identical")
    print(f"{'in-process':<34} {t_serial:8.2f} {1e3 * t_serial / n:9.1f} {1.0:9.2f}  -")
    print(f"{'Dask, 2 workers':<34} {t_dask:8.2f} {1e3 * t_dask / n:9.1f} {t_serial / t_dask:9.2f}  {same}")
    print(f"{'no-op estimator, in-process':<34} {t_noop_serial:8.2f} {1e3 * t_noop_serial / n:9.1f}")
    print(f"{'no-op estimator, Dask 2 workers':<34} {t_noop_dask:8.2f} {1e3 * t_noop_dask / n:9.1f}")
    overhead_ms = 1e3 * (t_noop_dask - t_noop_serial) / n
    print(f"\nengine overhead per frame (no-op on Dask minus in-process): {overhead_ms:.1f} ms")
    mean_est_ms = 1e3 * sum(serial.frame_times_s.values()) / n
    print(f"estimator alone, in-process: {mean_est_ms:.1f} ms per frame (of {1e3 * t_serial / n:.1f} ms with scoring)")


if __name__ == "__main__":
    main()
