"""The pure helpers of tests/benchmarks/bench_generated.py: the OpenCV row's pose maker (the
training pose moved to the match, origin depth by eq. 3.26), its per-class match selection, and
the in-plane roll of a pose from the nearest training view."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from posemotion import _core
from posemotion.geometry import rodrigues
from posemotion.pose.templates import TemplateGeometry
from posemotion.render import sample_views

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_generated.py"
K = np.array([[500.0, 0.0, 320.0], [0.0, 500.0, 240.0], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_generated", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def template() -> TemplateGeometry:
    """Trained 0.8 m in front of the camera (origin at the principal point), box corner at
    (300, 220); four features 10 mm apart in depth around the origin."""
    T = np.eye(4)
    T[2, 3] = 0.8
    xy = np.array([[10.0, 10.0], [30.0, 10.0], [10.0, 30.0], [30.0, 30.0]])
    return TemplateGeometry(
        view=_core.TemplateView(T, K, np.array([300.0, 220.0])),
        T_cam_obj=T,
        grad_xy=xy,
        grad_angle=np.zeros(4),
        depth_xy=xy,
        depth_mm=np.array([790.0, 795.0, 800.0, 805.0]),
        pivot=xy.mean(0),
    )


def test_the_opencv_pose_is_the_training_pose_moved_to_the_match_at_the_scene_depth(bench):
    g = template()
    depth = np.zeros((480, 640), np.uint16)
    x, y = 340, 220  # the box found 40 px right of where it was trained
    for (fx, fy), d in zip(g.depth_xy.astype(int), g.depth_mm):
        depth[y + fy, x + fx] = int(d + 200)  # the object 200 mm further away
    depth[y + 20, x + 20] = 2500  # a feature over the background: not an inlier
    g.depth_xy = np.vstack([g.depth_xy, [20.0, 20.0]])
    g.depth_mm = np.append(g.depth_mm, 800.0)
    T = bench.opencv_pose(g, x, y, K, depth)
    np.testing.assert_allclose(T[:3, 3], [0.08, 0.0, 1.0], atol=1e-9)  # pixel (360, 240) at z = 1 m
    ray = T[:3, 3] / np.linalg.norm(T[:3, 3])
    np.testing.assert_allclose(T[:3, :3] @ [0.0, 0.0, 1.0], ray, atol=1e-9)  # seen as along the trained ray


def test_without_scene_depth_the_opencv_pose_keeps_the_template_distance(bench):
    g = template()
    for depth in (None, np.zeros((480, 640), np.uint16)):
        T = bench.opencv_pose(g, 340, 220, K, depth)
        np.testing.assert_allclose(T[:3, 3], [0.064, 0.0, 0.8], atol=1e-9)


def test_best_matches_keeps_n_per_wanted_class_and_skips_overlapping_boxes(bench):
    matches = [
        ["a", 0, 100, 100, 90.0],
        ["a", 1, 105, 102, 95.0],  # the best "a"; the first overlaps it
        ["a", 2, 300, 100, 85.0],
        ["a", 3, 500, 100, 84.0],  # a third "a": only two wanted
        ["b", 0, 100, 100, 80.0],  # another class may overlap
        ["c", 0, 0, 0, 99.0],  # not a target
    ]
    kept = bench.best_matches(matches, {"a": 2, "b": 1}, lambda c, t: (40, 40))
    assert kept == [("a", 1, 105, 102, 95.0), ("a", 2, 300, 100, 85.0), ("b", 0, 100, 100, 80.0)]


def test_roll_to_views_measures_the_roll_about_the_ray_also_off_the_optical_axis(bench):
    views = sample_views(n=50, radius=1.0, elevation=(-90.0, 90.0))
    ray = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])
    axis = np.cross([0.0, 0.0, 1.0], ray)
    R_ray = rodrigues(axis / np.linalg.norm(axis), float(np.arccos(ray[2])))  # optical axis -> ray
    T = np.eye(4)
    T[:3, :3] = R_ray @ rodrigues([0.0, 0.0, 1.0], np.radians(30.0)) @ views[7][:3, :3]
    T[:3, 3] = 0.9 * ray
    assert bench.roll_to_views(T, views) == pytest.approx(30.0, abs=1e-6)
    assert bench.roll_to_views(views[7], views) == pytest.approx(0.0, abs=1e-6)
