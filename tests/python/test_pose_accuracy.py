"""Synthetic ground truth (issue 5 acceptance, reduced): rotation error against the number of
template sets, on renders composited over real lmo frames, RGB only, no ICP.
The full table: tests/benchmarks/bench_pose_accuracy.py."""
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion import imageio, pose_accuracy

DATA = Path(__file__).resolve().parents[1] / "data" / "lmo_sample"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="module")
def setup():
    bgs = [imageio.read_color(p) for p in sorted((DATA / "rgb").glob("*.png"))[:4]]
    mesh = pm.Mesh.load(DATA / "models" / "obj_000001.ply", scale=0.001)
    return mesh, bgs


def test_test_poses_are_not_template_poses(setup):
    mesh, _ = setup
    P = pose_accuracy.random_test_poses(20, 0.6, seed=3)
    V = pm.sample_views(n=1000, radius=0.6, elevation=(10.0, 80.0))
    d = np.linalg.norm(P[:, None, :3, :] - V[None, :, :3, :], axis=(2, 3))
    assert d.min() > 1e-3


def test_error_falls_with_more_template_sets(setup):
    mesh, bgs = setup
    rows = pose_accuracy.synthetic_accuracy(mesh, "ape", K, bgs, n_sets=(100, 1000), n_poses=12, seed=5)
    few, many = rows
    assert few.detected >= 0.9 and many.detected >= 0.9
    assert np.median(many.rotation_deg) < np.median(few.rotation_deg)
    assert np.mean(np.minimum(many.rotation_deg, 90)) < np.mean(np.minimum(few.rotation_deg, 90))
    # the solid-angle model's bound falls the same way
    assert many.predicted_deg < few.predicted_deg


def test_median_rotation_error_at_1000_sets_at_most_3_degrees(setup):
    mesh, bgs = setup
    (row,) = pose_accuracy.synthetic_accuracy(mesh, "ape", K, bgs, n_sets=(1000,), n_poses=10, seed=7,
                                              edge_refine=2)
    assert row.detected >= 0.9
    assert np.median(row.rotation_deg) <= 3.0
    assert np.median(row.translation_mm) < 15.0
