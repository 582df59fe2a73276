"""se3_exp / se3_log / axis_angle through the Python API: curated angles near 0 and pi,
the deterministic choice exactly at pi, and validation of the input pose."""

import numpy as np
import pytest

import posemotion as pm

ANGLES = [0.0, 1e-12, 1e-8, 1e-5, 0.7, np.pi - 1e-6, np.pi - 1e-9, np.pi]


def rot(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = pm.skew(axis)
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


@pytest.mark.parametrize("angle", ANGLES)
def test_exp_log_round_trip(angle):
    rng = np.random.default_rng(7)
    for _ in range(50):
        H = np.eye(4)
        H[:3, :3] = rot(rng.normal(size=3), angle)
        H[:3, 3] = rng.uniform(-2, 2, 3)
        xi = pm.se3_log(H)
        assert xi.shape == (6,)
        assert abs(np.linalg.norm(xi[:3]) - angle) < 1e-15 * max(1, angle) + 1e-300
        assert np.abs(pm.se3_exp(xi) - H).max() < 1e-14


def test_log_of_exp_below_pi_and_axis_near_pi_keeps_sign():
    n = np.array([0.3, -0.5, 0.81])
    n /= np.linalg.norm(n)
    for eps in (1e-3, 1e-6, 1e-9):
        w = pm.so3_log(rot(n, np.pi - eps))
        assert np.linalg.norm(w - (np.pi - eps) * n) < 1e-8


def test_exactly_pi_is_deterministic():
    n = np.array([0.2, -0.9, 0.3])
    n /= np.linalg.norm(n)
    R = 2 * np.outer(n, n) - np.eye(3)
    axis, angle = pm.axis_angle(R)
    assert angle == pytest.approx(np.pi, abs=1e-15)
    # Documented choice: the component with the largest |n_k| is positive.
    assert axis[1] > 0
    np.testing.assert_allclose(axis, -n, atol=1e-14)
    axis2, _ = pm.axis_angle(R.copy())
    np.testing.assert_array_equal(axis, axis2)


def test_se3_log_validates_input():
    H = np.eye(4)
    H[0, 0] = 1.01
    with pytest.raises(ValueError, match="orthonormal"):
        pm.se3_log(H)
    with pytest.raises(ValueError, match="shape"):
        pm.se3_log(np.eye(3))
    bad = np.eye(4)
    bad[3, 0] = 0.5
    with pytest.raises(ValueError, match="last row"):
        pm.se3_log(bad)
    nan = np.eye(4)
    nan[1, 2] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        pm.se3_log(nan)
    with pytest.raises(ValueError, match="shape"):
        pm.se3_exp(np.zeros(5))


def test_report_h1_is_projected():
    from posemotion.motion.tasks import BOTTLE_POSES

    H = pm.validate_pose(BOTTLE_POSES["H1"])
    R = H[:3, :3]
    assert np.abs(R.T @ R - np.eye(3)).max() < 1e-15
    assert np.abs(pm.se3_exp(pm.se3_log(H)) - H).max() < 1e-15
