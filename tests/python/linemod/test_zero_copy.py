"""Images reach the detector without a copy when they are C-contiguous, and are never written."""

import numpy as np
import pytest

from posemotion import _core, linemod


def _address(a: np.ndarray) -> int:
    return a.__array_interface__["data"][0]


def test_a_large_contiguous_image_is_read_in_place():
    color = np.zeros((4000, 6000, 3), np.uint8)  # 72 MB
    depth = np.zeros((4000, 6000), np.uint16)
    mask = np.zeros((4000, 6000), bool)
    assert _core._linemod_image_address(color, "color") == _address(color)
    assert _core._linemod_image_address(depth, "depth") == _address(depth)
    assert _core._linemod_image_address(mask, "mask") == _address(mask)


def test_a_strided_image_is_copied_once_into_contiguous_pixels():
    color = np.zeros((200, 400, 3), np.uint8)
    view = color[:, ::2]
    assert _core._linemod_image_address(view, "color") != _address(color)


@pytest.fixture
def scene():
    rng = np.random.default_rng(0)
    color = np.full((240, 320, 3), 90, np.uint8)
    color[80:160, 100:200] = rng.integers(150, 255, (80, 100, 3), dtype=np.uint8)
    mask = np.zeros((240, 320), np.uint8)
    mask[80:160, 100:200] = 255
    return color, mask


def test_matching_leaves_the_image_unchanged_and_a_strided_view_matches_like_its_copy(scene):
    color, mask = scene
    det = linemod.Detector(modalities=("color_gradient",))
    det.add_template("box", color, mask)
    before = color.copy()
    matches = det.match(color, threshold=50.0)
    np.testing.assert_array_equal(color, before)
    assert matches
    wide = np.zeros((240, 640, 3), np.uint8)
    wide[:, ::2] = color
    strided = det.match(wide[:, ::2], threshold=50.0)
    assert [(m.template_id, m.x, m.y, m.similarity) for m in strided] == [
        (m.template_id, m.x, m.y, m.similarity) for m in matches
    ]
