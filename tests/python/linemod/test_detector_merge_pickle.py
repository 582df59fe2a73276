"""Detectors trained apart merge into the one trained in one go; a detector pickles as its
saved bytes (what ships it to Dask workers); ``copy`` with or without its template sets."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion import linemod

ROOT = Path(__file__).resolve().parents[3]
K = np.array([[572.4114, 0, 325.2611], [0, 573.57043, 242.04899], [0, 0, 1]])
MODELS = ROOT / "tests/data/lmo_sample/models"


def saved(det, path) -> bytes:
    det.save(str(path))
    return Path(path).read_bytes()


@pytest.fixture(scope="module")
def meshes():
    return {f"obj_{i:06d}": pm.Mesh.load(MODELS / f"obj_{i:06d}.ply", scale=0.001) for i in (1, 5)}


def test_merging_parts_gives_the_detector_trained_in_one_go(meshes, tmp_path):
    views = pm.sample_views(8, radius=0.6)
    settings = {"modalities": ("color_gradient", "depth_normal"), "num_features": 40}
    together = linemod.Detector(**settings)
    for cid, mesh in meshes.items():
        pm.train_object(together, mesh, cid, K, (640, 480), views, progress=False)
    merged = linemod.Detector(**settings)
    for cid, mesh in meshes.items():
        part = merged.copy(templates=False)
        pm.train_object(part, mesh, cid, K, (640, 480), views, progress=False)
        merged.merge(part)
    assert merged.num_templates() == together.num_templates() > 8
    assert saved(merged, tmp_path / "a.pmlm") == saved(together, tmp_path / "b.pmlm")
    with pytest.raises(ValueError, match="other: its num_features differ"):
        merged.merge(linemod.Detector(modalities=settings["modalities"], num_features=20))
    assert merged.num_templates() == together.num_templates()  # unchanged by the refused merge


def test_pickle_and_copy_keep_every_template_set(meshes, tmp_path):
    det = linemod.Detector(modalities=("color_gradient",), num_threads=2, nms_iou=0.3)
    pm.train_object(det, meshes["obj_000001"], "obj_000001", K, (640, 480), pm.sample_views(6, radius=0.6))
    back = pickle.loads(pickle.dumps(det))
    assert saved(back, tmp_path / "back.pmlm") == saved(det, tmp_path / "det.pmlm")
    assert back.num_threads == 2 and back.class_ids == det.class_ids
    np.testing.assert_array_equal(back.template_info(3)["T_cam_obj"], det.template_info(3)["T_cam_obj"])
    assert saved(det.copy(), tmp_path / "copy.pmlm") == saved(det, tmp_path / "det.pmlm")
    empty = det.copy(templates=False)
    assert len(empty) == 0 and empty.num_threads == 2 and empty.modalities == ["color_gradient"]
    with pytest.raises(ValueError, match="pickled LinemodDetector"):
        linemod.Detector.__new__(linemod.Detector).__setstate__(b"not a detector")


def test_a_mesh_pickles_as_its_arrays_and_renders_the_same(meshes):
    mesh = meshes["obj_000005"]
    back = pickle.loads(pickle.dumps(mesh))
    for name in ("vertices", "faces", "normals", "colors"):
        a, b = getattr(mesh, name), getattr(back, name)
        assert (a is None and b is None) or np.array_equal(a, b)
    T = np.eye(4)
    T[2, 3] = 0.5
    a, b = pm.render(mesh, T, K, (640, 480)), pm.render(back, T, K, (640, 480))
    assert a.mask.any()
    np.testing.assert_array_equal(a.depth_mm, b.depth_mm)
    np.testing.assert_array_equal(a.color, b.color)
