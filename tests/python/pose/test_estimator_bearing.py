"""The bearing pipeline on the bundled RGB-D frame (the demo's headline): train (cached),
estimate, refine; errors against the ArUco ground truth, symmetry-aware."""

import numpy as np
import pytest

from posemotion.app import bearing as pipelines
from posemotion.evaluation.datasets import BearingFrame


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("pmcache")


def test_views_cover_the_ground_truth_band():
    V = pipelines.bearing_views()
    frame = BearingFrame()

    # elevation of the camera above the plane normal to the symmetry axis (model y)
    def elevation(T):
        d = -T[:3, :3].T @ T[:3, 3]
        return np.degrees(np.arcsin(d[1] / np.linalg.norm(d)))

    els = np.array([elevation(T) for T in V])
    assert els.min() <= elevation(frame.T_cam_obj) <= els.max()
    assert len(V) == 21 * 4 * 19


def test_bearing_pose_from_the_pipeline(cache):
    det, mesh = pipelines.train_bearing_detector(cache_dir=cache)
    assert len(list(cache.glob("bearing-*.pmlm"))) == 1
    det2, _ = pipelines.train_bearing_detector(cache_dir=cache)  # from the cache
    assert det2.num_templates() == det.num_templates() > 1000
    h = pipelines.estimate_bearing_pose(detector=det2)
    e = pipelines.bearing_errors(h.T_cam_obj)
    # measured with the support-plane step: axis 0.9 deg, reprojection 2.1 px, depth residual
    # 3.0 mm (the issue asks 3, 3, 3); without it the axis was 5.7 deg off
    assert e["axis_deg"] < 2.0
    assert e["reprojection_px"] <= 3.0
    assert e["depth_residual_mm"] <= 3.0
    assert h.refined
    assert 3.0 < h.support_tilt_deg < 10.0  # the board turned the axis by ~6.5 deg


def test_bearing_errors_of_the_ground_truth_are_zero_in_the_image():
    frame = BearingFrame()
    e = pipelines.bearing_errors(frame.T_cam_obj, frame)
    assert e["axis_deg"] < 0.01 and e["reprojection_px"] < 1e-3
    with pytest.raises(ValueError):
        pipelines.bearing_errors(np.full((4, 4), np.nan), frame)
