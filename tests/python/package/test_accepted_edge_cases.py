"""Edge cases that are accepted on purpose (README, "Bad input, corrupt files, long runs"): each
gives a defined, useful result rather than an error."""

from __future__ import annotations

import numpy as np

import posemotion as pm
from posemotion import linemod

K = np.array([[60.0, 0.0, 32.0], [0.0, 60.0, 24.0], [0.0, 0.0, 1.0]])


def _trained():
    rng = np.random.default_rng(4)
    color = (rng.random((48, 64, 3)) * 255).astype(np.uint8)
    mask = np.zeros((48, 64), np.uint8)
    mask[8:40, 8:56] = 1
    det = linemod.Detector(modalities=("color_gradient",), T=(2, 4), num_features=16)
    det.add_template("a", color, mask)
    return det


def test_an_image_smaller_than_every_template_has_no_matches():
    det = _trained()  # the template box is about 48 x 32 pixels
    assert det.match(np.zeros((20, 20, 3), np.uint8), threshold=0.0) == []


def test_a_detector_without_templates_round_trips_and_matches_nothing(tmp_path):
    det = linemod.Detector(modalities=("color_gradient", "color_names"), T=(2, 4))
    path = tmp_path / "empty.pmd"
    det.save(str(path))
    back = linemod.Detector.load(str(path))
    assert len(back) == 0 and back.class_ids == []
    assert back.match(np.zeros((48, 64, 3), np.uint8), threshold=0.0) == []


def test_nan_in_a_float_depth_image_is_no_measurement_like_zero():
    depth_m = np.full((6, 8), 0.8, np.float32)
    depth_m[2, 3] = np.nan
    zeroed = depth_m.copy()
    zeroed[2, 3] = 0.0
    points = pm.depth_to_points(depth_m, K)
    assert np.all(np.isfinite(points))
    np.testing.assert_array_equal(points, pm.depth_to_points(zeroed, K))
    assert len(points) == depth_m.size - 1
