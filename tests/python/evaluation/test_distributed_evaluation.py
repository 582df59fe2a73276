"""Evaluation on a local Dask cluster of 2 worker processes gives what the in-process run
gives; a worker killed mid-run, a failing frame and an interrupted run lose nothing and
count no frame twice.

The estimator is the command line's (LINEMOD with a tiny detector trained here, the
pose stages, ICP off: the sample has no depth) on 6 frames of the LINEMOD-Occluded sample."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import pickle
import shutil
import signal
import sys
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion.app.dataset_estimator import dataset_estimator
from posemotion.evaluation import FramesFailed, evaluate, evaluate_results

distributed = pytest.importorskip("distributed", reason='Dask is not installed (pip install ".[distributed]")')
cloudpickle = pytest.importorskip("cloudpickle")
# The estimator wrappers below are shipped to the workers by value: they cannot import this file.
cloudpickle.register_pickle_by_value(sys.modules[__name__])

ROOT = Path(__file__).resolve().parents[3]
OBJECTS = [1, 5, 8]


@pytest.fixture(scope="module")
def lmo(tmp_path_factory):
    """The first 6 frames of the LINEMOD-Occluded sample as a BOP scene of their own (fast)."""
    src = ROOT / "tests/data/lmo_sample"
    dst = tmp_path_factory.mktemp("lmo6")
    ids = pm.datasets.BopScene(src).image_ids[:6]
    for name in ("scene_gt.json", "scene_gt_info.json", "scene_camera.json"):
        table = json.loads((src / name).read_text())
        (dst / name).write_text(json.dumps({str(i): table[str(i)] for i in ids}))
    shutil.copy(src / "camera.json", dst / "camera.json")
    (dst / "rgb").mkdir()
    for i in ids:
        shutil.copy(src / "rgb" / f"{i:06d}.png", dst / "rgb" / f"{i:06d}.png")
    (dst / "models").symlink_to(src / "models")
    return pm.datasets.BopScene(dst)


@pytest.fixture(scope="module")
def estimator(lmo, tmp_path_factory):
    cache = tmp_path_factory.mktemp("detectors")
    # 60 views over the sphere at one distance: a few objects found at a test's budget
    return dataset_estimator(
        lmo,
        templates=60,
        radius=0.9,
        inplane=(0.0,),
        elevation=(-90.0, 90.0),
        objects=OBJECTS,
        cache_dir=cache,
        progress=False,
    )


@pytest.fixture(scope="module")
def serial(lmo, estimator):
    return evaluate(lmo, estimator, objects=OBJECTS, progress=False)


def _plain(value):
    """Numbers as Python numbers (np.float64 and float print alike), tuples as tuples."""
    if isinstance(value, (list, tuple)):
        return tuple(_plain(v) for v in value)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    return value


def comparable(result):
    """Everything of a result but the measured times, as text (NaN compares equal as text)."""
    instances = [repr(_plain(dataclasses.astuple(dataclasses.replace(r, time_s=0.0)))) for r in result.instances]
    estimates = [
        repr((int(e.scene_id), int(e.im_id), int(e.obj_id), float(e.score), _plain(e.T_cam_obj.ravel().tolist())))
        for e in result.estimates
    ]
    summaries = [
        repr(_plain(dataclasses.astuple(dataclasses.replace(s, mean_time_per_frame_ms=0.0))))
        for s in result.summaries()
    ]
    return {
        "instances": instances,
        "estimates": estimates,
        "summaries": summaries,
        "frames": list(result.frame_times_s),
        "frames_per_object": result.frames_per_object,
        "width": result.image_width,
    }


def csv_without(path, column):
    rows = Path(path).read_text().splitlines()
    head = rows[0].split(",")
    k = head.index(column)
    return [",".join(c for i, c in enumerate(r.split(",")) if i != k) for r in rows]


def color_key(color):
    return hashlib.blake2b(np.ascontiguousarray(color).tobytes(), digest_size=8).hexdigest()


def frame_lines(path):
    return [json.loads(line) for line in Path(path).read_text().splitlines()[1:]]


def test_the_estimator_and_its_detector_pickle(lmo, estimator):
    frame = lmo[3]
    back = pickle.loads(pickle.dumps(estimator))
    a = estimator(frame.color, frame.depth, frame.K)
    b = back(frame.color, frame.depth, frame.K)
    assert len(a) == len(b) > 0
    for x, y in zip(a, b):
        assert x["obj_id"] == y["obj_id"] and x["score"] == y["score"]
        np.testing.assert_array_equal(x["T_cam_obj"], y["T_cam_obj"])


def test_two_workers_give_the_serial_results(lmo, estimator, serial, dask_client, tmp_path):
    assert sum(r.found for r in serial.instances) >= 5  # a real run: the estimator finds objects
    assert sum(r.correct for r in serial.instances) >= 1
    result = evaluate(lmo, estimator, objects=OBJECTS, progress=False, scheduler=dask_client)
    assert comparable(result) == comparable(serial)
    for name, r in (("serial", serial), ("dask", result)):
        r.to_csv(tmp_path / f"{name}.csv", per_instance=True)
        r.to_bop_csv(tmp_path / f"{name}-bop.csv")
        r.to_csv(tmp_path / f"{name}-table.csv")
    assert csv_without(tmp_path / "dask.csv", "time_s") == csv_without(tmp_path / "serial.csv", "time_s")
    assert csv_without(tmp_path / "dask-bop.csv", "time") == csv_without(tmp_path / "serial-bop.csv", "time")
    table = "mean_time_per_frame_ms"
    assert csv_without(tmp_path / "dask-table.csv", table) == csv_without(tmp_path / "serial-table.csv", table)
    # the estimator ran on the workers, one process each, not here
    times = [t for t in result.frame_times_s.values() if math.isfinite(t)]
    assert len(times) == len(lmo)


class CountsUnpickling:
    """An estimator that notes the process id in ``folder/revived`` every time it is unpickled."""

    def __init__(self, inner, folder):
        self.inner = inner
        self.folder = str(folder)

    def __reduce__(self):
        return (_revive, (self.inner, self.folder))

    def __call__(self, color, depth, K):
        return self.inner(color, depth, K)


def _revive(inner, folder):
    with open(os.path.join(folder, "revived"), "a") as fh:
        fh.write(f"{os.getpid()}\n")
    return CountsUnpickling(inner, folder)


def test_the_estimator_is_shipped_once_per_worker_not_per_frame(lmo, estimator, serial, dask_client, tmp_path):
    counted = CountsUnpickling(estimator, tmp_path)
    result = evaluate(lmo, counted, objects=OBJECTS, progress=False, scheduler=dask_client)
    assert comparable(result) == comparable(serial)
    pids = (tmp_path / "revived").read_text().split()
    assert os.getpid() not in map(int, pids)  # it ran on the workers
    assert len(pids) == len(set(pids)) <= 2 < len(lmo)  # once in each worker that ran frames


def test_scoring_a_results_file_on_dask_equals_serial(lmo, serial, dask_client, tmp_path):
    serial.to_bop_csv(tmp_path / "est.csv")
    estimates = pm.evaluation.read_bop_results(tmp_path / "est.csv")
    a = evaluate_results(lmo, estimates, objects=OBJECTS, progress=False)
    b = evaluate_results(lmo, estimates, objects=OBJECTS, progress=False, scheduler=dask_client)
    assert comparable(b) == comparable(a)


class Counting:
    """Counts its calls in this process (the in-process runs)."""

    def __init__(self, inner):
        self.inner = inner
        self.calls = 0

    def __call__(self, color, depth, K):
        self.calls += 1
        return self.inner(color, depth, K)


class FailsOn:
    """Raises on one frame (recognised by its colour image)."""

    def __init__(self, inner, key):
        self.inner = inner
        self.key = key

    def __call__(self, color, depth, K):
        if color_key(color) == self.key:
            raise RuntimeError("the estimator broke on this frame")
        return self.inner(color, depth, K)


class KillsItsWorkerOnce:
    """On one frame, the first call kills the worker process running it (SIGKILL: no clean-up),
    as a crashed or pre-empted machine would; the marker file tells the retry to go on."""

    def __init__(self, inner, key, marker):
        self.inner = inner
        self.key = key
        self.marker = str(marker)

    def __call__(self, color, depth, K):
        if color_key(color) == self.key and not os.path.exists(self.marker):
            distributed.get_worker()  # ValueError outside a worker: never kill the test process
            Path(self.marker).write_text(str(os.getpid()))
            os.kill(os.getpid(), signal.SIGKILL)
        return self.inner(color, depth, K)


@pytest.mark.parametrize("on_dask", [False, True], ids=["in-process", "dask"])
def test_a_failing_frame_names_its_ids_and_the_others_are_kept(lmo, estimator, serial, dask_client, tmp_path, on_dask):
    victim = lmo[2]
    frames = tmp_path / "frames.jsonl"
    engine = {"scheduler": dask_client} if on_dask else {}
    broken = FailsOn(estimator, color_key(victim.color))
    scene = pm.evaluation.bop_results.scene_id_of(lmo)
    with pytest.raises(FramesFailed, match=f"scene {scene} image {victim.image_id}: RuntimeError: the estimator broke"):
        evaluate(lmo, broken, objects=OBJECTS, progress=False, frames=frames, **engine)
    try:
        evaluate(lmo, broken, objects=OBJECTS, progress=False, frames=frames, **engine)
    except FramesFailed as exc:  # the re-run tries the failed frame only, and fails again
        assert [(f.scene_id, f.image_id) for f in exc.failures] == [(scene, victim.image_id)]
        assert exc.completed == len(lmo) - 1 and exc.frames_log == frames
    kept = frame_lines(frames)
    assert sorted(r["image_id"] for r in kept) == sorted(i for i in lmo.image_ids if i != victim.image_id)
    fixed = Counting(estimator)
    result = evaluate(lmo, fixed, objects=OBJECTS, progress=False, frames=frames, **engine)
    if not on_dask:
        assert fixed.calls == 1  # only the frame that had failed
    assert comparable(result) == comparable(serial)
    assert sorted(r["image_id"] for r in frame_lines(frames)) == sorted(lmo.image_ids)


def test_an_interrupted_run_resumes_from_its_frame_log(lmo, estimator, serial, tmp_path):
    frames = tmp_path / "frames.jsonl"
    evaluate(lmo, estimator, objects=OBJECTS, progress=False, frames=frames)
    lines = frames.read_text().splitlines(keepends=True)
    assert len(lines) == 1 + len(lmo)
    frames.write_text("".join(lines[:3]) + lines[3][:40])  # 2 frames, then a write cut short
    counting = Counting(estimator)
    result = evaluate(lmo, counting, objects=OBJECTS, progress=False, frames=frames)
    assert counting.calls == len(lmo) - 2
    assert comparable(result) == comparable(serial)
    with pytest.raises(ValueError, match="frames: .* was written with objects=\\[1, 5, 8\\]"):
        evaluate(lmo, estimator, objects=[1], progress=False, frames=frames)
    (tmp_path / "junk.jsonl").write_text("not json\n")
    with pytest.raises(ValueError, match="not a posemotion frame log"):
        evaluate(lmo, estimator, objects=OBJECTS, progress=False, frames=tmp_path / "junk.jsonl")


def test_a_worker_killed_mid_run_loses_no_frame_and_counts_none_twice(lmo, estimator, serial, dask_client, tmp_path):
    victim = lmo[len(lmo) // 2]
    marker = tmp_path / "killed"
    frames = tmp_path / "frames.jsonl"
    before = set(dask_client.scheduler_info()["workers"])
    killer = KillsItsWorkerOnce(estimator, color_key(victim.color), marker)
    result = evaluate(lmo, killer, objects=OBJECTS, progress=False, scheduler=dask_client, frames=frames)
    assert marker.is_file()  # a worker did die on the victim frame
    assert int(marker.read_text()) != os.getpid()
    ids = [r["image_id"] for r in frame_lines(frames)]
    assert sorted(ids) == sorted(lmo.image_ids)  # every frame once in the log
    assert comparable(result) == comparable(serial)  # and once in the result, in frame order
    dask_client.wait_for_workers(2, timeout=120)  # the nanny replaced the dead worker
    assert set(dask_client.scheduler_info()["workers"]) != before


def test_dask_needs_an_indexable_dataset(lmo, dask_client):
    frames = list(lmo)[:2]

    class Frames:
        models_info = lmo.models_info
        objects = lmo.objects

        def __iter__(self):
            return iter(frames)

        def __len__(self):
            return len(frames)

    with pytest.raises(ValueError, match="dataset: frames run on Dask are read by index"):
        evaluate(Frames(), lambda c, d, K: [], progress=False, scheduler=dask_client)


@pytest.mark.parametrize(
    "engine, message",
    [
        ({"workers": 0}, "workers: expected 1 to 256"),
        ({"workers": True}, "workers: expected 1 to 256"),
        ({"scheduler": ""}, "scheduler: expected an address"),
        ({"scheduler": 8786}, "scheduler: expected an address .* got int"),
        ({"workers": 2, "scheduler": "tcp://localhost:8786"}, "not both"),
    ],
)
def test_bad_engine_arguments(lmo, engine, message):
    with pytest.raises(ValueError, match=message):
        evaluate(lmo, lambda c, d, K: [], progress=False, **engine)
