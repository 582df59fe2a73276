"""Support-plane refinement: robust plane fit, minimal axis alignment, and the estimator's
``support_plane=True`` step on a synthetic tilted board with the bearing housing on it."""

import math

import numpy as np
import pytest

import posemotion as pm
from posemotion import _core, linemod
from posemotion.evaluation.datasets import BearingFrame
from posemotion.pose import PoseHypothesis, support_plane

K = np.array([[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]])


def _angle(a, b):
    return math.degrees(math.acos(min(1.0, abs(float(a @ b)) / np.linalg.norm(a) / np.linalg.norm(b))))


def test_fit_plane_ignores_outliers_and_orients_towards_the_camera():
    rng = np.random.default_rng(1)
    n = np.array([0.1, -0.6, -0.79])
    n /= np.linalg.norm(n)
    e1 = np.cross(n, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    c = np.array([0.0, 0.0, 0.7])
    uv = rng.uniform(-0.1, 0.1, (800, 2))
    P = c + uv[:, :1] * e1 + uv[:, 1:] * e2 + rng.normal(0, 0.001, (800, 1)) * n
    out = c + rng.uniform(-0.1, 0.1, (300, 3))  # clutter: 27 % of the points
    nf, d, inl = support_plane.fit_plane(np.vstack([P, out]), threshold=0.003)
    assert nf[2] < 0
    assert _angle(nf, n) < 0.5
    assert abs(nf @ c + d) < 0.002
    assert inl[:800].mean() > 0.95
    assert support_plane.fit_plane(np.zeros((2, 3))) is None


def test_align_axis_is_the_minimal_rotation():
    R = _core.rodrigues(np.array([0.3, 0.5, 0.1]) / np.linalg.norm([0.3, 0.5, 0.1]), 0.7)
    n = np.array([0.0, -0.8, -0.6])
    R2, tilt = support_plane.align_axis(R, [0, 1, 0], n)
    a0, a1 = R @ [0, 1.0, 0], R2 @ [0, 1.0, 0]
    assert _angle(a1, n) < 1e-6
    assert tilt == pytest.approx(_angle(a0, n), abs=1e-6)
    assert np.allclose(R2 @ R2.T, np.eye(3), atol=1e-9)
    k = np.cross(a0, a1)  # minimal: the rotation axis is perpendicular to both
    Q = R2 @ R.T
    w = np.array([Q[2, 1] - Q[1, 2], Q[0, 2] - Q[2, 0], Q[1, 0] - Q[0, 1]])
    assert _angle(w, k) < 1e-4


def _board_scene(mesh, T):
    """Colour and depth of the mesh standing on a 0.3 m square board under its lowest
    point (model y), both seen at T."""
    y0 = float(mesh.vertices[:, 1].min())
    s = 0.15
    V = np.array([[-s, y0, -s], [s, y0, -s], [s, y0, s], [-s, y0, s]])
    board = pm.Mesh(V, np.array([[0, 1, 2], [0, 2, 3]]), colors=np.full((4, 3), 90, np.uint8))
    rb, ro = pm.render(board, T, K, (640, 480)), pm.render(mesh, T, K, (640, 480))
    zb = np.where(rb.mask > 0, rb.depth_mm, 0).astype(np.float64)
    zo = np.where(ro.mask > 0, ro.depth_mm, 0).astype(np.float64)
    obj = (zo > 0) & ((zb == 0) | (zo <= zb))
    depth = np.where(obj, zo, zb).astype(np.uint16)
    color = np.where(obj[..., None], ro.color, np.where((zb > 0)[..., None], rb.color, 0)).astype(np.uint8)
    return color, depth


def test_support_plane_turns_a_tilted_estimate_upright():
    frame = BearingFrame()
    mesh = pm.Mesh.load(frame.model_path, scale=0.001)
    # a board tilted 35 deg towards the camera, the part upright on it (model y = normal)
    T = np.eye(4)
    T[:3, :3] = _core.rodrigues(np.array([1.0, 0, 0]), math.radians(180 - 35)) @ _core.rodrigues(
        np.array([0, 1.0, 0]), 0.4
    )
    T[:3, 3] = [0.02, 0.01, 0.6]
    color, depth = _board_scene(mesh, T)
    det = linemod.Detector(modalities=("color_gradient",))
    est = pm.PoseEstimator(det, {"bearing": mesh}, support_plane=True, rest_axes={"bearing": [0, 1, 0]})
    wrong = T.copy()
    tilt_axis = np.cross(T[:3, 1], [0.3, 0.0, 1.0])  # perpendicular to the rest axis
    wrong[:3, :3] = _core.rodrigues(tilt_axis / np.linalg.norm(tilt_axis), math.radians(5.0)) @ T[:3, :3]
    h = PoseHypothesis("bearing", wrong, 1.0, 0, similarity=100.0)
    est.refine_support(h, color, depth, K)
    truth_axis = T[:3, 1]
    assert _angle(wrong[:3, 1], truth_axis) > 4.9
    assert _angle(h.T_cam_obj[:3, 1], truth_axis) < 0.5
    assert h.support_tilt_deg == pytest.approx(5.0, abs=0.6)
    assert np.linalg.norm(h.T_cam_obj[:3, 3] - T[:3, 3]) < 0.004


def test_support_plane_needs_rest_axes():
    mesh = pm.Mesh.load(BearingFrame().model_path, scale=0.001)
    det = linemod.Detector(modalities=("color_gradient",))
    with pytest.raises(ValueError, match="rest_axes"):
        pm.PoseEstimator(det, {"bearing": mesh}, support_plane=True)
    with pytest.raises(ValueError, match="rest_axes"):
        pm.PoseEstimator(det, {"bearing": mesh}, support_plane=True, rest_axes={"bearing": [0, 0, 0]})
    with pytest.raises(ValueError, match="rest_axes"):
        pm.PoseEstimator(det, {"bearing": mesh}, rest_axes={"other": [0, 1, 0]})


def test_support_plane_leaves_the_pose_alone_without_a_plane_or_beyond_the_tilt_limit():
    frame = BearingFrame()
    mesh = pm.Mesh.load(frame.model_path, scale=0.001)
    T = np.eye(4)
    T[:3, :3] = _core.rodrigues(np.array([1.0, 0, 0]), math.radians(180 - 35))
    T[:3, 3] = [0.0, 0.0, 0.6]
    color, depth = _board_scene(mesh, T)
    det = linemod.Detector(modalities=("color_gradient",))
    est = pm.PoseEstimator(
        det, {"bearing": mesh}, support_plane=True, rest_axes={"bearing": [0, 1, 0]}, max_support_tilt_deg=10.0
    )
    far = T.copy()
    far[:3, :3] = _core.rodrigues(np.array([0.0, 0, 1.0]), math.radians(20.0)) @ T[:3, :3]
    h = est.refine_support(PoseHypothesis("bearing", far.copy(), 1.0, 0, similarity=100.0), color, depth, K)
    assert math.isnan(h.support_tilt_deg) and np.array_equal(h.T_cam_obj, far)
    no_board = np.zeros_like(depth)  # no depth at all: no plane
    h = est.refine_support(PoseHypothesis("bearing", T.copy(), 1.0, 0, similarity=100.0), color, no_board, K)
    assert math.isnan(h.support_tilt_deg) and np.array_equal(h.T_cam_obj, T)


def test_fit_plane_rejects_non_finite_points():
    with pytest.raises(ValueError, match="NaN"):
        support_plane.fit_plane(np.full((10, 3), np.nan))
