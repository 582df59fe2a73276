"""Point sets and depth images above the budgets of the extension are refused with a
ValueError naming the argument before anything is copied: a zero-stride view (np.broadcast_to)
can claim billions of points while holding one."""

from __future__ import annotations

import numpy as np
import pytest

import posemotion as pm
from posemotion import _core

K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])
HUGE_POINTS = np.broadcast_to(np.zeros((1, 3)), (2_000_000_000, 3))
HUGE_IMAGE = (40000, 40000)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: pm.icp(HUGE_POINTS, np.zeros((10, 3)), np.eye(4)), "source"),
        (lambda: pm.icp(np.zeros((10, 3)), HUGE_POINTS, np.eye(4)), "target"),
        (lambda: pm.voxel_downsample(HUGE_POINTS, 0.01), "points"),
        (lambda: pm.estimate_normals(HUGE_POINTS), "points"),
        (lambda: pm.estimate_covariances(HUGE_POINTS), "points"),
        (lambda: _core.nearest_distances(HUGE_POINTS, np.zeros((3, 3))), "query"),
    ],
)
def test_point_sets_above_the_budget(call, name):
    with pytest.raises(ValueError, match=rf"{name}: 2000000000 points are more than the budget of {_core.MAX_POINTS}"):
        call()


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: pm.depth_to_points(np.broadcast_to(np.ones((1, 1), np.uint16), HUGE_IMAGE), K), "depth"),
        (
            lambda: pm.icp_projective(
                np.zeros((10, 3)), np.broadcast_to(np.ones((1, 1), np.uint16), HUGE_IMAGE), K, np.eye(4)
            ),
            "depth",
        ),
        (
            lambda: pm.io.write_png("/tmp/never.png", np.broadcast_to(np.zeros((1, 1, 3), np.uint8), (*HUGE_IMAGE, 3))),
            "image",
        ),
    ],
)
def test_images_above_the_budget(call, name):
    with pytest.raises(ValueError, match=rf"{name}: image of 40000 x 40000 pixels is larger than the budget"):
        call()


def test_a_broadcast_view_within_the_budget_is_read_correctly():
    view = np.broadcast_to(np.array([[0.1, 0.2, 0.3]]), (50, 3))
    down = pm.voxel_downsample(view, 0.01)
    np.testing.assert_allclose(np.asarray(down).reshape(-1, 3), [[0.1, 0.2, 0.3]])


def test_meshes_above_the_budget_are_refused_before_any_copy():
    faces = np.array([[0, 1, 2]])
    with pytest.raises(ValueError, match="vertices: 2000000000 rows are more than the budget"):
        pm.Mesh(HUGE_POINTS, faces)
    huge_faces = np.broadcast_to(np.zeros((1, 3), np.int64), (2_000_000_000, 3))
    with pytest.raises(ValueError, match="faces: 2000000000 rows are more than the budget"):
        pm.Mesh(np.zeros((3, 3)), huge_faces)
