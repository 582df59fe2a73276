"""Benchmark of evaluation on Dask: in-process against a local cluster of 2 worker processes.

On a generated BOP scene (``synthesize_scenes`` of LM-O models over the bundled RGB-D
backgrounds, with depth: VSD and ICP run) or on the LINEMOD-Occluded sample (``--lmo``, RGB
only), with the command line's estimator (``dataset_estimator``: LINEMOD templates trained
once into a temporary cache, the pose stages, depth refinement when there is depth). Prints:

* wall time of ``evaluate`` in-process and with ``scheduler=`` a 2-worker ``LocalCluster``
  (processes, one thread each; the cluster's start is timed apart), the best of alternating
  rounds, the speed-up, and whether the results are identical (all but the measured times);
* the engine's own cost per frame: the same two runs with an estimator that returns nothing
  and VSD off, so what is left is reading, shipping and scoring empty frames; the
  difference per frame is the overhead a frame pays for running as a Dask task;
* CPU seconds per frame (this process's threads, with the cluster's scheduler, plus the
  workers'): the work done, whatever share of the cores other jobs leave; on a machine shared
  with other sessions (Linux gives each session a share, not each process) the wall-clock
  speed-up needs idle cores;
* the size of the estimator as shipped (pickled, with its detector) and the time to pickle it.

Both engines run with single-threaded BLAS and OpenMP, as Dask starts its workers (the
script restarts itself with that environment), and ``--matcher-threads`` LINEMOD threads per
process. Run: ``.venv/bin/python tests/benchmarks/bench_distributed.py [--lmo] [--images 24]
[--templates 300] [--rounds 2] [--matcher-threads 1]`` (needs ``pip install ".[distributed]"``).
The machine's load average is printed: other jobs on a 2-core machine take from both runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import pickle
import sys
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


def cpu_seconds(client=None) -> float:
    """CPU seconds of this process (every thread; with a LocalCluster also its scheduler), plus
    those of the client's worker processes."""
    here = time.process_time()
    return here + (sum(client.run(time.process_time).values()) if client is not None else 0.0)


def generated_scene(folder: Path, images: int) -> pm.datasets.BopScene:
    meshes = {o: pm.Mesh.load(LMO / f"models/obj_{o:06d}.ply", scale=0.001) for o in OBJECTS}
    scenes = pm.datasets.synthesize_scenes(
        meshes, 1, output=folder / "scenes", images_per_scene=images, objects_per_image=(2, 4), seed=1, progress=False
    )
    return pm.datasets.BopScene(scenes[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lmo", action="store_true", help="the LINEMOD-Occluded sample (20 frames, no depth)")
    ap.add_argument("--images", type=int, default=24, help="frames of the generated scene (default: 24)")
    ap.add_argument("--templates", type=int, default=300, help="template sets per object (default: 300)")
    ap.add_argument("--rounds", type=int, default=2, help="alternating rounds of both engines (default: 2)")
    ap.add_argument(
        "--matcher-threads", type=int, default=1, help="LINEMOD matcher threads per process (default: 1; the CLI: 2)"
    )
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
    est.estimator.detector.num_threads = args.matcher_threads
    t_pickle, blob = timed(lambda: pickle.dumps(est))
    n = len(ds)
    print(f"data: {what}")
    print(
        f"estimator: {args.templates} template sets per object, trained in {t_train:.1f} s; pickled "
        f"{len(blob) / 1e6:.1f} MB in {1e3 * t_pickle:.0f} ms (shipped once per worker)"
    )
    blas = ", ".join(f"{k}={os.environ.get(k)}" for k in WORKER_ENVIRON)
    print(f"matcher threads per process: {est.estimator.detector.num_threads}; {blas} (as Dask's workers)")
    print(f"machine: {os.cpu_count()} cores, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")

    def nothing(color, depth, K):
        return []

    t_start = time.perf_counter()
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = distributed.Client(cluster)
    client.wait_for_workers(2)
    t_start = time.perf_counter() - t_start
    # Rounds alternate the two engines, so that a change of the machine's load hits both; the
    # best round of each is kept (the first in-process round also warms the estimator's caches,
    # the workers unpickle a cold estimator in every round).
    times = {"serial": [], "dask": [], "noop serial": [], "noop dask": []}
    cpu = {k: [] for k in times}

    def run(key, fn, on_dask):
        c = cpu_seconds(client if on_dask else None)
        t, out = timed(fn)
        cpu[key].append(cpu_seconds(client if on_dask else None) - c)
        times[key].append(t)
        return out

    try:
        for _ in range(args.rounds):
            serial = run("serial", lambda: evaluate(ds, est, objects=objects, progress=False), False)
            on_dask = run("dask", lambda: evaluate(ds, est, objects=objects, progress=False, scheduler=client), True)
            noop = {"objects": objects, "progress": False, "compute_vsd": False}
            run("noop serial", lambda: evaluate(ds, nothing, **noop), False)
            run("noop dask", lambda: evaluate(ds, nothing, scheduler=client, **noop), True)
    finally:
        client.close()
        cluster.close()
    best = {k: min(range(len(v)), key=v.__getitem__) for k, v in times.items()}
    t_serial, t_dask, t_noop_serial, t_noop_dask = (times[k][best[k]] for k in times)
    c_serial, c_dask, c_noop_serial, c_noop_dask = (cpu[k][best[k]] for k in times)
    print(f"rounds: {args.rounds}; " + "; ".join(f"{k} {' '.join(f'{t:.2f}' for t in v)} s" for k, v in times.items()))
    same = comparable(on_dask) == comparable(serial)
    print(f"local cluster of 2 worker processes started in {t_start:.1f} s (not in the times below)\n")
    print(f"{'run':<34} {'wall s':>8} {'ms/frame':>9} {'speed-up':>9} {'CPU ms/frame':>13}  identical")
    print(f"{'in-process':<34} {t_serial:8.2f} {1e3 * t_serial / n:9.1f} {1.0:9.2f} {1e3 * c_serial / n:13.1f}  -")
    print(
        f"{'Dask, 2 workers':<34} {t_dask:8.2f} {1e3 * t_dask / n:9.1f} {t_serial / t_dask:9.2f} "
        f"{1e3 * c_dask / n:13.1f}  {same}"
    )
    print(
        f"{'no-op estimator, in-process':<34} {t_noop_serial:8.2f} {1e3 * t_noop_serial / n:9.1f} {'':9} "
        f"{1e3 * c_noop_serial / n:13.1f}"
    )
    print(
        f"{'no-op estimator, Dask 2 workers':<34} {t_noop_dask:8.2f} {1e3 * t_noop_dask / n:9.1f} {'':9} "
        f"{1e3 * c_noop_dask / n:13.1f}"
    )
    overhead_ms = 1e3 * (t_noop_dask - t_noop_serial) / n
    overhead_cpu_ms = 1e3 * (c_noop_dask - c_noop_serial) / n
    print(
        f"\nengine overhead per frame (no-op on Dask minus in-process): {overhead_ms:.1f} ms wall, "
        f"{overhead_cpu_ms:.1f} ms CPU"
    )
    worker_ms = 1e3 * sum(on_dask.frame_times_s.values()) / n
    print(f"estimator on a worker: {worker_ms:.1f} ms per frame (wall, in the worker)")
    mean_est_ms = 1e3 * sum(serial.frame_times_s.values()) / n
    print(f"estimator alone, in-process: {mean_est_ms:.1f} ms per frame (of {1e3 * t_serial / n:.1f} ms with scoring)")


#: What Dask's nanny sets in each worker process (``distributed.nanny.pre-spawn-environ``):
#: single-threaded BLAS and OpenMP. The in-process run gets the same, or it would be measured
#: with BLAS threads competing with the matcher's on the same cores.
WORKER_ENVIRON = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}

if __name__ == "__main__":
    if any(k not in os.environ for k in WORKER_ENVIRON):  # before NumPy starts its threads: run anew
        os.environ.update({k: os.environ.get(k, v) for k, v in WORKER_ENVIRON.items()})
        os.execv(sys.executable, [sys.executable, *sys.argv])
    main()
