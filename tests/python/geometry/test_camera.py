"""posemotion.geometry: rotation angle, projection and back-projection against their
definitions, and the checks of their inputs."""

import math

import numpy as np
import pytest

from posemotion import geometry as G

K = np.array([[572.4, 0.0, 325.3], [0.0, 573.6, 242.0], [0.0, 0.0, 1.0]])


def _random_pose(rng):
    T = G.se3_exp(np.r_[rng.normal(size=3), rng.normal(size=3) * 0.1])
    T[2, 3] += 1.0
    return T


def test_rotation_angle_is_the_angle_of_the_relative_rotation():
    rng = np.random.default_rng(3)
    for _ in range(50):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0.0, math.pi)
        Ra = G.se3_exp(np.r_[rng.normal(size=3), 0, 0, 0])[:3, :3]
        Rb = Ra @ G.rodrigues(axis, angle)
        assert G.rotation_angle(Ra, Rb) == pytest.approx(angle, abs=1e-9)
        assert G.rotation_angle_deg(Rb, Ra) == pytest.approx(math.degrees(angle), abs=1e-7)


def test_rotation_angle_keeps_its_digits_near_zero_and_pi():
    R = G.rodrigues([0.0, 0.0, 1.0], 1e-9)
    assert G.rotation_angle(np.eye(3), R) == pytest.approx(1e-9, rel=1e-6)  # arccos would read ~2e-8
    assert G.rotation_angle(np.eye(3), G.rodrigues([1.0, 0.0, 0.0], math.pi)) == pytest.approx(math.pi, abs=1e-12)
    T = np.eye(4)
    T[:3, :3] = R
    assert G.rotation_angle(np.eye(4), T) == pytest.approx(1e-9, rel=1e-6)


def test_project_is_the_pinhole_model():
    rng = np.random.default_rng(4)
    T = _random_pose(rng)
    X = rng.normal(size=(100, 3)) * 0.05
    P = X @ T[:3, :3].T + T[:3, 3]
    expected = (P @ K.T)[:, :2] / P[:, 2:3]
    np.testing.assert_allclose(G.project(X, T, K), expected, rtol=1e-12, atol=1e-9)


def test_points_behind_the_camera_do_not_project():
    uv = G.project(np.array([[0.0, 0.0, -2.0], [0.0, 0.0, 0.5]]), np.eye(4), K)
    assert not np.all(np.isfinite(uv[0]))
    np.testing.assert_allclose(uv[1], K[:2, 2])


def test_backproject_inverts_project():
    rng = np.random.default_rng(5)
    P = rng.uniform([-0.3, -0.2, 0.4], [0.3, 0.2, 2.0], size=(200, 3))
    uv = G.project(P, np.eye(4), K)
    np.testing.assert_allclose(G.backproject(uv, P[:, 2], K), P, atol=1e-12)


@pytest.mark.parametrize(
    "bad",
    [np.eye(4), np.diag([-1.0, 1.0, 1.0]), np.full((3, 3), np.nan), "K"],
)
def test_validate_intrinsics_names_the_argument(bad):
    with pytest.raises(ValueError, match="camera"):
        G.validate_intrinsics(bad, "camera")
