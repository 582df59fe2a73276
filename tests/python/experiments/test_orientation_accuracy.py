"""Synthetic ground truth (issue 5 acceptance, reduced): rotation error against the number of
template sets, on renders composited over real lmo frames, RGB only, no ICP; both stages
(template match alone, and with the dense edge search). The full table (8 models x 200
poses x 100/300/1000/3000 sets): tests/benchmarks/bench_pose_accuracy.py."""

from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion.experiments import orientation as pose_accuracy
from posemotion.io import image as imageio

DATA = Path(__file__).resolve().parents[2] / "data" / "lmo_sample"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="module")
def backgrounds():
    return [imageio.read_color(p) for p in sorted((DATA / "rgb").glob("*.png"))[:4]]


def test_test_poses_are_not_template_poses():
    P = pose_accuracy.random_test_poses(20, 0.6, seed=3)
    V = pm.sample_views(n=1000, radius=0.6, elevation=(10.0, 80.0))
    d = np.linalg.norm(P[:, None, :3, :] - V[None, :, :3, :], axis=(2, 3))
    assert d.min() > 1e-3
    near = pose_accuracy.nearest_view_deg(P, V)
    assert np.all(near > 0) and np.all(near < 3.0)  # the 1000-view spacing
    assert np.allclose(pose_accuracy.nearest_view_deg(V[:5], V), 0.0, atol=1e-5)


@pytest.fixture(scope="module", params=["obj_000001", "obj_000009"])
def stages(request, backgrounds):
    mesh = pm.Mesh.load(DATA / "models" / f"{request.param}.ply", scale=0.001)
    return pose_accuracy.synthetic_accuracy_stages(
        mesh, request.param, K, backgrounds, n_sets=(100, 1000), n_poses=12, seed=5
    )


def test_error_falls_with_more_template_sets(stages):
    few, many = stages["match"]
    assert few.detected >= 0.9 and many.detected >= 0.9
    assert np.median(many.rotation_deg) < np.median(few.rotation_deg)
    assert np.mean(np.minimum(many.rotation_deg, 90)) < np.mean(np.minimum(few.rotation_deg, 90))
    # the solid-angle model's bound and the nearest view's error fall the same way
    assert many.predicted_deg < few.predicted_deg
    assert np.median(many.nearest_deg) < np.median(few.nearest_deg)
    # The edge search starts from the match and already lands within ~1.5 degrees at 100
    # sets (7 degrees spacing), so its error plateaus: more sets must not make it worse.
    few_e, many_e = stages["+edges"]
    assert np.median(many_e.rotation_deg) < np.median(few_e.rotation_deg) + 0.5
    assert np.median(few_e.rotation_deg) < np.median(few.rotation_deg)


def test_median_rotation_error_at_1000_sets_at_most_3_degrees(stages):
    row = stages["+edges"][1]
    assert row.n_sets == 1000 and row.detected >= 0.9
    assert np.median(row.rotation_deg) <= 3.0
    assert np.median(row.translation_mm) < 15.0
    # the edge search is what brings it below the template spacing: the match alone is worse
    assert np.median(row.rotation_deg) < np.median(stages["match"][1].rotation_deg)
