"""Bindings of the pose primitives: roll, origin depth, pose from a match, 3-D NMS."""
import numpy as np
import pytest

import posemotion as pm
from posemotion import _core


def test_roll_from_sign_flipped_orientations():
    rng = np.random.default_rng(3)
    t = rng.uniform(-np.pi, np.pi, 300)
    s = t + 0.12 + np.where(rng.random(300) < 0.5, np.pi, 0.0) + rng.normal(0, 0.01, 300)
    r = _core.estimate_inplane_roll(t, s)
    assert abs(r.theta - 0.12) < 0.005
    with pytest.raises(ValueError, match="scene_angles"):
        _core.estimate_inplane_roll(t, s[:10])


def test_pose_from_match_round_trip_at_training_place():
    K = np.array([[600.0, 0, 320], [0, 600, 240], [0, 0, 1]])
    T = np.eye(4)
    T[:3, 3] = [0, 0, 0.7]
    view = _core.TemplateView(T, K, np.array([300.0, 220.0]))
    out = _core.pose_from_match(view, 300.0, 220.0, K)
    np.testing.assert_allclose(out, T, atol=1e-12)
    with pytest.raises(ValueError, match="focal"):
        _core.pose_from_match(view, 0.0, 0.0, np.diag([0.0, 1.0, 1.0]))


def test_gradient_angles_reject_wrong_image():
    with pytest.raises(ValueError, match="color"):
        _core.gradient_angles_at(np.zeros((10, 10), np.uint8), np.array([[5, 5]]))
    img = np.zeros((40, 40, 3), np.uint8)
    img[:, 20:] = 200  # vertical edge: gradient along x
    a = _core.gradient_angles_at(img, np.array([[20, 20], [5, 5]]))
    assert abs(np.sin(a[0])) < 1e-6 and np.isnan(a[1])


def test_nms_3d_merges_same_class_only():
    P = np.array([[0, 0, 0.5], [0.01, 0, 0.5], [0.01, 0, 0.5]])
    kept = _core.nms_3d(P, [1.0, 2.0, 0.5], [0, 0, 1], [0.05])
    assert kept == [1, 2]
