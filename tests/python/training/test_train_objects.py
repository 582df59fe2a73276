"""train_objects: several objects into one detector, in-process or one Dask task per object
on a local cluster of 2 worker processes; the saved detector is the same byte for byte."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion import linemod
from posemotion.training import train_objects

DATA = Path(__file__).resolve().parents[2] / "data" / "lmo_sample" / "models"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])
MODALITIES = ("color_gradient", "depth_normal")


@pytest.fixture(scope="module")
def meshes():
    return {f"obj_{i:06d}": pm.Mesh.load(DATA / f"obj_{i:06d}.ply", scale=0.001) for i in (1, 5, 8)}


@pytest.fixture(scope="module")
def views():
    # one view sees nothing (the object far outside the image): it is skipped, which must not
    # shift the ids of the views after it
    V = pm.sample_views(n=10, radius=0.6, elevation=(10.0, 80.0))
    V[4, 0, 3] += 5.0
    return V


def saved(det, path) -> bytes:
    det.save(str(path))
    return Path(path).read_bytes()


def summary(results):
    return [(r.class_id, r.template_ids, r.view_index, r.skipped) for r in results]


def test_in_process_equals_one_train_object_call_per_object(meshes, views, tmp_path):
    one_by_one = linemod.Detector(modalities=MODALITIES)
    expected = [pm.train_object(one_by_one, m, cid, K, (640, 480), views, progress=False) for cid, m in meshes.items()]
    det = linemod.Detector(modalities=MODALITIES)
    results = train_objects(det, meshes, K, (640, 480), views, progress=False)
    assert summary(results) == summary(expected)
    assert saved(det, tmp_path / "a.pmlm") == saved(one_by_one, tmp_path / "b.pmlm")


def test_two_workers_give_the_serial_detector_byte_for_byte(meshes, views, dask_client, tmp_path):
    # both start from a detector that already holds a class: the parts' ids continue after it
    def start():
        det = linemod.Detector(modalities=MODALITIES, num_threads=2)
        pm.train_object(det, meshes["obj_000001"], "first", K, (640, 480), views[:3], progress=False)
        return det

    serial, dask = start(), start()
    expected = train_objects(serial, meshes, K, (640, 480), views, progress=False)
    results = train_objects(dask, list(meshes.items()), K, (640, 480), views, progress=False, scheduler=dask_client)
    assert summary(results) == summary(expected)
    assert [[i for i, _ in r.skipped] for r in results] == [[4]] * 3 and min(r.added for r in results) > 0
    assert results[0].template_ids[0] == 3  # after the 3 sets of "first"
    assert dask.num_threads == 2 and dask.class_ids == ["first", *meshes]
    assert saved(dask, tmp_path / "dask.pmlm") == saved(serial, tmp_path / "serial.pmlm")
    for tid, vi in zip(results[2].template_ids, results[2].view_index):
        np.testing.assert_allclose(dask.template_info(tid)["T_cam_obj"], views[vi], atol=1e-12)


@pytest.mark.parametrize(
    "objects, kwargs, message",
    [
        ({}, {}, "objects: expected at least one"),
        ([("a", None)], {}, "objects: 'a' has a NoneType"),
        ([("a", "mesh.ply")], {}, "expected a posemotion.Mesh"),
        ([("", "x")], {}, "objects: entry 0 has class_id ''"),
        (["a"], {}, "objects: entry 0 is not a"),
        ("twice", {}, "objects: class ids given twice: \\['a'\\]"),
        ("ok", {"views": None}, "views: required"),
        ("ok", {"workers": 0}, "workers: expected 1 to 256"),
    ],
)
def test_bad_input_names_the_argument(meshes, views, objects, kwargs, message):
    mesh = meshes["obj_000001"]
    if objects == "twice":
        objects = [("a", mesh), ("a", mesh)]
    elif objects == "ok":
        objects = {"a": mesh}
    args = {"views": views, **kwargs}
    det = linemod.Detector()
    with pytest.raises(ValueError, match=message):
        train_objects(det, objects, K, (640, 480), progress=False, **args)
    assert len(det) == 0


def test_on_dask_bad_views_are_refused_before_anything_is_shipped(meshes, dask_client):
    det = linemod.Detector()
    bad = np.eye(4)[None]  # the object origin in the camera centre
    with pytest.raises(ValueError, match="views: pose 0 puts the object origin behind the camera"):
        train_objects(det, meshes, K, (640, 480), bad, scheduler=dask_client)
    assert len(det) == 0
