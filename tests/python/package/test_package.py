"""The package, its CLI and the boundary validation of poses."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion.motion.tasks import BOTTLE_POSES


def test_version_matches_extension():
    assert pm.__version__ == pm._core.__version__
    assert pm.__version__.count(".") == 2


def test_report_h1_is_projected_onto_so3():
    H = pm.validate_pose(BOTTLE_POSES["H1"], "H1")
    R = H[:3, :3]
    assert np.abs(R.T @ R - np.eye(3)).max() < 1e-14
    assert np.abs(R - BOTTLE_POSES["H1"][:3, :3]).max() < 1e-4


@pytest.mark.parametrize(
    "H, message",
    [
        (np.diag([1.0, 1.0, 1.0, 2.0]), "last row"),
        (np.diag([1.1, 1.0, 1.0, 1.0]), "orthonormal"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "reflection"),
        (np.full((4, 4), np.nan), "NaN"),
    ],
)
def test_bad_poses_raise_value_error_naming_the_problem(H, message):
    with pytest.raises(ValueError, match=message):
        pm.validate_pose(H, "H_start")


def test_skew_matches_cross_product():
    rng = np.random.default_rng(0)
    w, x = rng.normal(size=3), rng.normal(size=3)
    np.testing.assert_allclose(pm.skew(w) @ x, np.cross(w, x), atol=1e-15)
    np.testing.assert_allclose(pm.vee(pm.skew(w)), w, atol=1e-15)


@pytest.mark.parametrize(
    "argv",
    [[str(Path(sys.executable).with_name("posemotion")), "--help"], [sys.executable, "-m", "posemotion", "--help"]],
    ids=["console_script", "python_m"],
)
def test_cli_help(argv):
    out = subprocess.run(argv, capture_output=True, text=True, check=True)
    assert "demo" in out.stdout


def test_project_to_so3_gives_the_nearest_rotation():
    rng = np.random.default_rng(1)
    R = pm.se3_exp(np.r_[rng.normal(size=3), 0, 0, 0])[:3, :3]
    noisy = R + 1e-3 * rng.normal(size=(3, 3))
    P = pm._core.project_to_so3(noisy)
    np.testing.assert_allclose(P.T @ P, np.eye(3), atol=1e-14)
    assert np.linalg.det(P) > 0
    assert np.abs(P - R).max() < 3e-3
    np.testing.assert_allclose(pm._core.project_to_so3(R), R, atol=1e-14)
