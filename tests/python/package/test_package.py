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


PUBLIC_NAMES = [
    "PoseEstimator",
    "PoseHypothesis",
    "EstimatorSettings",
    "icp",
    "icp_projective",
    "icp_multiscale",
    "estimate_normals",
    "estimate_covariances",
    "depth_to_points",
    "voxel_downsample",
    "read_point_cloud",
    "plan_motion",
    "MotionLimits",
    "MotionSequence",
    "Motion",
    "se3_exp",
    "se3_log",
    "so3_log",
    "axis_angle",
    "rodrigues",
    "skew",
    "vee",
    "validate_pose",
    "rigid_inverse",
    "Mesh",
    "render",
    "render_many",
    "sample_views",
    "views_for_accuracy",
    "train_object",
    "TrainResult",
]


@pytest.mark.parametrize("name", PUBLIC_NAMES)
def test_public_names_of_the_readme_are_callable(name):
    assert callable(getattr(pm, name))


def test_public_modules_keep_their_names():
    assert pm.linemod.Detector is pm._core.LinemodDetector
    assert pm.accuracy.templates_for_accuracy(0.05) > 0
    assert pm.tasks.bottle_pouring_task is pm.motion.tasks.bottle_pouring_task
    assert pm.metrics.add_s is pm.evaluation.metrics.add_s
    assert pm.datasets.BearingFrame is pm.evaluation.datasets.BearingFrame
    assert pm.imageio.read_color is pm.io.read_color
    assert callable(pm.experiments.similarity_curve) and callable(pm.experiments.measured_orientation_error)


@pytest.mark.parametrize(
    "module, name",
    [
        ("posemotion.demo", "pose_errors"),
        ("posemotion.setpoints", "write_csv"),
        ("posemotion.report_example", "BOTTLE_POSES"),
        ("posemotion.evaluation", "evaluate"),
        ("posemotion.estimator", "PoseEstimator"),
        ("posemotion.pipelines", "estimate_bearing_pose"),
        ("posemotion.tasks", "BOTTLE_LIMITS"),
        ("posemotion.support_plane", "fit_plane"),
    ],
)
def test_import_paths_of_the_flat_layout_still_work(module, name):
    import importlib

    assert hasattr(importlib.import_module(module), name)
