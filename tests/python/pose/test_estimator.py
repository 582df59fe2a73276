"""PoseEstimator: pose from a match (eq. 3.6-3.9, 3.26), checks, 3-D NMS, ICP refinement."""

from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion import _core, linemod
from posemotion.evaluation import metrics
from posemotion.pose import color_agreement

DATA = Path(__file__).resolve().parents[2] / "data" / "lmo_sample"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="module")
def trained():
    mesh = pm.Mesh.load(DATA / "models" / "obj_000001.ply", scale=0.001)
    views = pm.sample_views(n=60, radius=0.6, elevation=(10.0, 80.0), inplane=(-10, 0, 10))
    det = linemod.Detector(modalities=("color_gradient",))
    res = pm.train_object(det, mesh, "ape", K=K, size=(640, 480), views=views, progress=False)
    return det, mesh, views, res


def _scene(mesh, T, background=None):
    r = pm.render(mesh, T, K, (640, 480))
    color = np.zeros((480, 640, 3), np.uint8) if background is None else background.copy()
    m = r.mask > 0
    color[m] = r.color[m]
    return color, r.depth_mm


def test_training_view_gives_back_its_own_pose(trained):
    det, mesh, views, res = trained
    est = pm.PoseEstimator(det, {"ape": mesh})
    for k in (0, len(res.template_ids) // 2):
        tid, vi = res.template_ids[k], res.view_index[k]
        color, _ = _scene(mesh, views[vi])
        g = est.geometry(tid)
        off = det.template_info(tid)["offset"]
        Kt = det.template_info(tid)["K"]
        # the training crop's corner in the full image: K's principal point moved by the crop
        x = off[0] + int(round(K[0, 2] - Kt[0, 2]))
        y = off[1] + int(round(K[1, 2] - Kt[1, 2]))
        m = det.similarity(tid, color, x=x, y=y)
        assert m.similarity > 99.0
        h = est.hypothesis_from_match(m, color, None, K, check=False)
        assert abs(h.roll) < np.radians(0.3)
        assert metrics.rotation_error_deg(h.T_cam_obj, views[vi]) < 0.3
        assert np.linalg.norm(h.T_cam_obj[:3, 3] - views[vi][:3, 3]) < 1e-3
        T0 = _core.pose_from_match(g.view, float(x), float(y), K, 0.0, g.pivot, float("nan"))
        np.testing.assert_allclose(T0, views[vi], atol=1e-9)


def test_estimate_between_templates_rgb_and_depth(trained):
    det, mesh, views, res = trained
    est = pm.PoseEstimator(det, {"ape": mesh}, threshold=75.0)
    T = pm.sample_views(n=1, radius=0.6, elevation=(45.0, 45.0), inplane=(4.0,))[0]
    color, depth = _scene(mesh, T)
    hyps = est.estimate(color, None, K)
    assert hyps and isinstance(hyps[0], pm.PoseHypothesis)
    h = hyps[0]
    assert h.class_id == "ape" and 0 < h.score <= 1 and h.T_cam_obj.shape == (4, 4)
    assert metrics.rotation_error_deg(h.T_cam_obj, T) < 8.0
    assert np.linalg.norm(h.T_cam_obj[:3, 3] - T[:3, 3]) < 0.03
    hd = est.estimate(color, depth, K, refine=False)[0]
    assert abs(hd.T_cam_obj[2, 3] - T[2, 3]) < 0.01 and hd.depth_fraction > 0.5
    hr = est.estimate(color, depth, K, refine=True)[0]
    assert hr.refined and hr.icp_fitness > 0.5 and hr.icp_rmse < 0.003
    assert metrics.add(hr.T_cam_obj, T, mesh.vertices) < metrics.add(hd.T_cam_obj, T, mesh.vertices) + 1e-4
    assert metrics.add(hr.T_cam_obj, T, mesh.vertices) < 0.005


def test_depth_check_rejects_a_flat_wall(trained):
    det, mesh, views, res = trained
    est = pm.PoseEstimator(det, {"ape": mesh}, threshold=75.0)
    T = views[res.view_index[5]]
    color, depth = _scene(mesh, T)
    wall = np.where(depth > 0, 400, 0).astype(np.uint16)  # silhouette at the wrong, flat depth ...
    wall[depth == 0] = 400  # ... in front of a wall: features' depths cannot agree in relief
    hyps_ok = est.estimate(color, depth, K, refine=False)
    assert hyps_ok
    zs = [h.T_cam_obj[2, 3] for h in est.estimate(color, wall, K, refine=False)]
    assert all(abs(z - 0.4) < 0.05 for z in zs)  # whatever survives sits on the wall
    strict = pm.PoseEstimator(det, {"ape": mesh}, threshold=75.0, min_depth_fraction=0.95)
    flat = np.full_like(depth, 400)
    assert len(strict.estimate(color, flat, K, refine=False)) < len(hyps_ok) + 1


def test_nms_keeps_one_per_object(trained):
    det, mesh, views, res = trained
    est = pm.PoseEstimator(det, {"ape": mesh}, threshold=70.0)
    color, _ = _scene(mesh, views[res.view_index[3]])
    raw = [
        est.hypothesis_from_match(m, color, None, K, check=False) for m in det.match(color, threshold=70.0, nms=False)
    ]
    assert len(raw) > 1
    kept = est.suppress(raw)
    P = np.array([h.T_cam_obj[:3, 3] for h in kept])
    d = np.linalg.norm(P[:, None] - P[None], axis=2) + np.eye(len(P))
    assert np.all(d >= 0.3 * mesh.diameter)
    assert kept[0].score == max(h.score for h in raw)


def test_color_check():
    red = np.array([[200, 20, 20]] * 10, np.uint8)
    green = np.array([[20, 200, 20]] * 10, np.uint8)
    grey = np.array([[120, 120, 118]] * 10, np.uint8)
    assert color_agreement(red, red) == 1.0
    assert color_agreement(red, green) == 0.0
    assert color_agreement(grey, grey * 0 + 200) == 1.0
    assert color_agreement(grey, red) == 0.0


def test_bad_input(trained):
    det, mesh, _, _ = trained
    with pytest.raises(ValueError, match="meshes"):
        pm.PoseEstimator(det, {})
    with pytest.raises(ValueError, match="meshes"):
        pm.PoseEstimator(det, {"cat": mesh})
    with pytest.raises(ValueError, match="detector"):
        pm.PoseEstimator(object(), {"ape": mesh})
    with pytest.raises(ValueError, match="max_align"):
        pm.PoseEstimator(det, {"ape": mesh}, max_align=0)
    with pytest.raises(ValueError, match="threshold"):
        pm.PoseEstimator(det, {"ape": mesh}, threshold=120)
    est = pm.PoseEstimator(det, {"ape": mesh})
    with pytest.raises(ValueError, match="color"):
        est.estimate(np.zeros((480, 640), np.uint8), None, K)
    with pytest.raises(ValueError, match="depth"):
        est.estimate(np.zeros((480, 640, 3), np.uint8), np.zeros((10, 10), np.uint16), K)
    with pytest.raises(ValueError, match="color: expected an HxWx3 uint8 RGB image, got a list"):
        est.estimate(np.zeros((48, 64, 3), np.uint8).tolist(), None, K)
    with pytest.raises(ValueError, match="color: the image is empty"):
        est.estimate(np.zeros((0, 640, 3), np.uint8), None, K)
    with pytest.raises(ValueError, match=r"depth: .* got an array of shape \(480, 640\) and dtype float32"):
        est.estimate(np.zeros((480, 640, 3), np.uint8), np.zeros((480, 640), np.float32), K)
    with pytest.raises(ValueError, match="K"):
        est.estimate(np.zeros((480, 640, 3), np.uint8), None, None)
    with pytest.raises(ValueError, match="K"):
        est.estimate(np.zeros((480, 640, 3), np.uint8), None, np.full((3, 3), np.nan))


def test_inplane_roll_is_recovered_below_the_bin_width():
    """Section 3.4.3: one template at in-plane 0; scenes rolled by a few degrees (less than a
    22.5-degree orientation bin) give the roll back from the unquantised angles."""
    mesh = pm.Mesh.load(DATA / "models" / "obj_000001.ply", scale=0.001)
    T0 = pm.sample_views(n=1, radius=0.6, elevation=(50.0, 50.0))[0]
    det = linemod.Detector()
    pm.train_object(det, mesh, "ape", K=K, size=(640, 480), views=T0[None], progress=False)
    est = pm.PoseEstimator(det, {"ape": mesh}, threshold=60.0)
    for deg in (-6.0, 4.0, 8.0):
        T = pm.sample_views(n=1, radius=0.6, elevation=(50.0, 50.0), inplane=(deg,))[0]
        color, _ = _scene(mesh, T)
        h = est.estimate(color, None, K)[0]
        # views.py: T = Rz(angle) T0, the object turns clockwise on the image for +angle; the
        # roll is counter-clockwise with y down, i.e. the same sense in the camera frame
        assert abs(np.degrees(h.roll) - deg) < 1.5, (deg, np.degrees(h.roll))
        assert metrics.rotation_error_deg(h.T_cam_obj, T) < 1.5


def test_estimate_stages_equal_separate_estimates(trained):
    det, mesh, views, res = trained
    T = pm.sample_views(n=1, radius=0.6, elevation=(35.0, 35.0), inplane=(-3.0,))[0]
    color, _ = _scene(mesh, T)
    kw = dict(threshold=75.0, min_color_fraction=0.3)
    stages = pm.PoseEstimator(det, {"ape": mesh}, **kw).estimate_stages(color, None, K, edge_refine=(0, 2))
    assert set(stages) == {0, 2}
    for k in (0, 2):
        alone = pm.PoseEstimator(det, {"ape": mesh}, edge_refine=k, **kw).estimate(color, None, K, refine=False)
        assert len(alone) == len(stages[k]) > 0
        for a, b in zip(alone, stages[k]):
            np.testing.assert_array_equal(a.T_cam_obj, b.T_cam_obj)
            assert a.score == b.score and a.template_id == b.template_id
    # the edge search turned the best hypothesis closer to the truth than the match alone
    e0 = metrics.rotation_error_deg(stages[0][0].T_cam_obj, T)
    e2 = metrics.rotation_error_deg(stages[2][0].T_cam_obj, T)
    assert e2 < e0 and e2 < 3.0
