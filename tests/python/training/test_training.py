"""train_object: one template set per rendered view, poses stored with the sets, skips counted."""

from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion import linemod

DATA = Path(__file__).resolve().parents[2] / "data" / "lmo_sample" / "models"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="module")
def ape():
    return pm.Mesh.load(DATA / "obj_000001.ply", scale=0.001)


def test_every_view_gets_its_own_pose(ape, tmp_path):
    views = pm.sample_views(n=12, radius=0.6, elevation=(10.0, 80.0), inplane=(-15, 0, 15))
    det = linemod.Detector(modalities=("color_gradient", "depth_normal"))
    res = pm.train_object(det, ape, "ape", K=K, size=(640, 480), views=views, batch=7, progress=False)
    assert res.added + len(res.skipped) == len(views)
    assert res.added == det.num_templates("ape") >= 30
    for tid, vi in zip(res.template_ids, res.view_index):
        np.testing.assert_allclose(det.template_info(tid)["T_cam_obj"], views[vi], atol=1e-12)
    path = tmp_path / "ape.pmlm"
    det.save(str(path))
    back = linemod.Detector.load(str(path))
    for tid, vi in zip(res.template_ids, res.view_index):
        np.testing.assert_allclose(back.template_info(tid)["T_cam_obj"], views[vi], atol=1e-12)
        assert back.template_info(tid)["offset"] == det.template_info(tid)["offset"]


def _add_one_by_one(det, mesh, views, pad=6):
    """Reference: render each view, pad the crop, Detector.add_template."""
    for T in views:
        r = pm.render(mesh, T, K, (640, 480), crop=True, normals=False, cull_back="auto")
        x0, y0, w, h = r.bbox
        px0, py0 = max(0, x0 - pad), max(0, y0 - pad)
        px1, py1 = min(640, x0 + w + pad), min(480, y0 + h + pad)
        color = np.zeros((py1 - py0, px1 - px0, 3), np.uint8)
        mask = np.zeros(color.shape[:2], np.uint8)
        depth = np.zeros(color.shape[:2], np.uint16)
        sl = (slice(y0 - py0, y0 - py0 + h), slice(x0 - px0, x0 - px0 + w))
        color[sl], mask[sl], depth[sl] = r.color, r.mask, r.depth_mm
        Kc = K.copy()
        Kc[0, 2] -= px0
        Kc[1, 2] -= py0
        det.add_template("ape", color, mask, depth=depth, K=Kc, T_cam_obj=T)


def test_templates_equal_add_template_and_do_not_depend_on_threads(ape, tmp_path):
    views = pm.sample_views(n=5, radius=0.5, elevation=(10.0, 80.0), inplane=(-20, 20))
    mods = ("color_gradient", "depth_normal")
    ref = linemod.Detector(modalities=mods)
    _add_one_by_one(ref, ape, views)
    ref.save(str(tmp_path / "ref.pmlm"))
    for threads, batch in ((1, 128), (2, 3), (2, 128)):
        det = linemod.Detector(modalities=mods)
        res = pm.train_object(
            det, ape, "ape", K=K, size=(640, 480), views=views, threads=threads, batch=batch, progress=False
        )
        assert res.template_ids == list(range(len(views))) and not res.skipped
        det.save(str(tmp_path / "det.pmlm"))
        assert (tmp_path / "det.pmlm").read_bytes() == (tmp_path / "ref.pmlm").read_bytes(), (threads, batch)


def test_invisible_views_are_skipped_without_shifting_poses(ape):
    views = pm.sample_views(n=3, radius=0.6, elevation=(20.0, 60.0))
    away = views[1].copy()
    away[0, 3] += 5.0  # object far outside the image
    V = np.stack([views[0], away, views[2]])
    det = linemod.Detector()
    res = pm.train_object(det, ape, "ape", K=K, size=(640, 480), views=V, progress=False)
    assert [i for i, _ in res.skipped] == [1]
    assert res.view_index == [0, 2]
    np.testing.assert_allclose(det.template_info(res.template_ids[1])["T_cam_obj"], V[2], atol=1e-12)


def test_too_few_features_is_counted_not_raised(ape):
    far = pm.sample_views(n=2, radius=40.0, elevation=(30.0, 40.0))  # a few pixels wide
    det = linemod.Detector()
    res = pm.train_object(det, ape, "ape", K=K, size=(640, 480), views=far, progress=False)
    assert res.added == 0 and len(res.skipped) == 2
    assert det.num_templates() == 0


def test_bad_input(ape):
    det = linemod.Detector()
    views = pm.sample_views(n=2)
    with pytest.raises(ValueError, match="views"):
        pm.train_object(det, ape, "ape", K=K, size=(640, 480), views=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="views"):
        pm.train_object(det, ape, "ape", K=K, size=(640, 480), views=np.zeros((0, 4, 4)))
    bad = views.copy()
    bad[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="views"):
        pm.train_object(det, ape, "ape", K=K, size=(640, 480), views=bad)
    with pytest.raises(ValueError, match="K"):
        pm.train_object(det, ape, "ape", K=np.eye(2), size=(640, 480), views=views)
    with pytest.raises(ValueError, match="class_id"):
        pm.train_object(det, ape, "", K=K, size=(640, 480), views=views)
    with pytest.raises(ValueError, match="mesh"):
        pm.train_object(det, "ape.ply", "ape", K=K, size=(640, 480), views=views)
    sheared = views.copy()
    sheared[1, 0, 1] += 0.2  # not a rotation
    with pytest.raises(ValueError, match=r"views\[1\]"):
        pm.train_object(det, ape, "ape", K=K, size=(640, 480), views=sheared, batch=1)
    assert det.num_templates() == 0  # rejected before the first batch
    with pytest.raises(ValueError, match="threads"):
        pm.train_object(det, ape, "ape", K=K, size=(640, 480), views=views, threads=-1)
    behind = views.copy()
    behind[:, 2, 3] = -0.5
    with pytest.raises(ValueError, match="behind"):
        pm.train_object(det, ape, "ape", K=K, size=(640, 480), views=behind)
